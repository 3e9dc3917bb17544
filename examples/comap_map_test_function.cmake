# comap_map_test(<name> EXIT <code> ARGS <argument>... [PROGRAM <target, default comap-map>]
#                [STDOUT <file>] [STDOUT_HAS <text>...]
#                [STDERR_HAS <text>...] [STDERR_LACKS <text>...] [FILE <name> [FILE_SAME <file>] [FILE_HAS <text>...]]
#                [NO_FILES <name or glob>...] [EXISTS <name>...] [SETUP <step>...] [IS_SYMLINK <name>...]
#                [ROBOT_NEAR <NAME:X:Y:HEADING:MM:MRAD>...] [LANDMARK_NEAR <ID:X:Y:MM>...] [STDOUT_EMPTY] [STDERR_EMPTY]
#                [TEST_PREFIX <prefix, default comap_map_>]): run comap-map (or PROGRAM) on the
# fixtures in examples/data/tests and check what it did (comap_map_test.cmake, through cmake -P).
# Included by examples/ and by tests/data/, which runs the tools on whole datasets.
function(comap_map_test name)
  cmake_parse_arguments(PARSE_ARGV 1 check "STDOUT_EMPTY;STDERR_EMPTY" "EXIT;STDOUT;FILE;FILE_SAME;PROGRAM;TEST_PREFIX"
                        "ARGS;STDOUT_HAS;STDERR_HAS;FILE_HAS;NO_FILES;STDERR_LACKS;EXISTS;SETUP;IS_SYMLINK;ROBOT_NEAR;LANDMARK_NEAR")
  if(NOT DEFINED check_PROGRAM)
    set(check_PROGRAM comap-map)
  endif()
  if(NOT DEFINED check_TEST_PREFIX)
    set(check_TEST_PREFIX comap_map_)
  endif()
  set(definitions "-DPROGRAM=$<TARGET_FILE:${check_PROGRAM}>" "-DDATA=${CMAKE_CURRENT_FUNCTION_LIST_DIR}/data/tests"
                  "-DWORK=${CMAKE_CURRENT_BINARY_DIR}/comap_map_tests/${name}" "-DEXIT=${check_EXIT}")
  foreach(list ARGS STDOUT_HAS STDERR_HAS FILE_HAS NO_FILES STDERR_LACKS EXISTS SETUP IS_SYMLINK ROBOT_NEAR LANDMARK_NEAR)
    if(DEFINED check_${list})
      list(JOIN check_${list} "|" joined)
      list(APPEND definitions "-D${list}=${joined}")
    endif()
  endforeach()
  foreach(single STDOUT FILE FILE_SAME)
    if(DEFINED check_${single})
      list(APPEND definitions "-D${single}=${check_${single}}")
    endif()
  endforeach()
  foreach(flag STDOUT_EMPTY STDERR_EMPTY)
    if(check_${flag})
      list(APPEND definitions "-D${flag}=ON")
    endif()
  endforeach()
  add_test(NAME ${check_TEST_PREFIX}${name}
           COMMAND "${CMAKE_COMMAND}" ${definitions} -P "${CMAKE_CURRENT_FUNCTION_LIST_DIR}/comap_map_test.cmake")
endfunction()
