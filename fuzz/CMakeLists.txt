# libFuzzer targets, one per entry point: fuzz_NAME from NAME_fuzz.cpp, each with its seed corpus
# in corpus/NAME. ctest runs every target for COMAP_FUZZ_SECONDS on a scratch copy of the corpus
# (new inputs go to the build tree, never into the sources) and fails on any finding.
if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  message(FATAL_ERROR "COMAP_BUILD_FUZZERS needs clang's libFuzzer: configure with the fuzz preset")
endif()
set(COMAP_FUZZ_SECONDS 10 CACHE STRING "How long ctest runs each fuzz target [s]")
# A fixed seed makes the bounded runs in CI repeatable: a change that fails them fails them again
# on replay, and a pass does not hinge on luck. Long campaigns run the targets by hand, seeds free.
set(COMAP_FUZZ_SEED 1 CACHE STRING "libFuzzer's -seed for the ctest runs (0: a new one each run)")

# The heavy templates of the layers several targets use compiled once, instrumented as the targets
# are (coverage and sanitizers). Only fuzz_shared_map calls the map layer, and it compiles the few
# solvers it calls: its instances would compile every map solver (the trajectory solver, the
# smoother) for nothing.
set(comap_fuzz_flags -fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer)
comap_add_instances(comap_fuzz_instances LAYERS core io)
target_compile_options(comap_fuzz_instances PRIVATE -fsanitize=fuzzer-no-link ${comap_fuzz_flags})
target_link_libraries(comap_fuzz_instances PRIVATE comap_warnings)

file(GLOB comap_fuzz_sources CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/*_fuzz.cpp")
foreach(source IN LISTS comap_fuzz_sources)
  get_filename_component(name "${source}" NAME_WE)
  string(REGEX REPLACE "_fuzz$" "" name "${name}")
  add_executable(fuzz_${name} "${source}")
  target_include_directories(fuzz_${name} PRIVATE "${CMAKE_CURRENT_SOURCE_DIR}" "${PROJECT_SOURCE_DIR}/tests")
  target_link_libraries(fuzz_${name} PRIVATE comap_fuzz_instances comap_warnings)
  target_compile_options(fuzz_${name} PRIVATE -fsanitize=fuzzer ${comap_fuzz_flags})
  target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer,address,undefined)
  set(scratch "${CMAKE_CURRENT_BINARY_DIR}/corpus/${name}")
  file(MAKE_DIRECTORY "${scratch}" "${CMAKE_CURRENT_BINARY_DIR}/findings")
  add_test(NAME fuzz_${name}
           COMMAND fuzz_${name} -max_total_time=${COMAP_FUZZ_SECONDS} -seed=${COMAP_FUZZ_SEED} -timeout=10 -rss_limit_mb=2048
                   -print_final_stats=1 "-artifact_prefix=${CMAKE_CURRENT_BINARY_DIR}/findings/${name}-"
                   "${scratch}" "${CMAKE_CURRENT_SOURCE_DIR}/corpus/${name}")
  math(EXPR test_timeout "${COMAP_FUZZ_SECONDS} + 120")
  set_tests_properties(fuzz_${name} PROPERTIES LABELS fuzz TIMEOUT ${test_timeout})
endforeach()
