find_package(doctest REQUIRED)
include(doctest)

file(GLOB_RECURSE comap_test_sources CONFIGURE_DEPENDS
  "${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp")
# tests/data (whole real-data runs) is a program of its own, built with COMAP_BUILD_DATA_TESTS.
list(FILTER comap_test_sources EXCLUDE REGEX "/tests/data/")
# The tests with libapriltag's detector (and adapters/apriltag.hpp, which includes its header).
if(NOT COMAP_WITH_APRILTAG)
  list(FILTER comap_test_sources EXCLUDE REGEX "/tests/adapters/apriltag_test\\.cpp$")
endif()

# Each public header compiles on its own: one generated translation unit per header, a compile
# check only (an object library nothing links). Its precompiled header holds only what every
# comap header includes anyway (Eigen's Core and Geometry), so a missing include still fails.
if(COMAP_TEST_HEADER_UNITS)
  file(GLOB_RECURSE comap_public_headers CONFIGURE_DEPENDS
    RELATIVE "${PROJECT_SOURCE_DIR}/include" "${PROJECT_SOURCE_DIR}/include/comap/*.hpp")
  # The instance headers define instances (comap_instances compiles them once).
  list(FILTER comap_public_headers EXCLUDE REGEX "/instantiate\\.hpp$")
  if(NOT COMAP_WITH_APRILTAG)
    list(FILTER comap_public_headers EXCLUDE REGEX "/adapters/apriltag\\.hpp$")
  endif()
  set(comap_header_units "")
  foreach(header IN LISTS comap_public_headers)
    string(MAKE_C_IDENTIFIER "${header}" unit_name)
    set(unit "${CMAKE_CURRENT_BINARY_DIR}/header_units/${unit_name}.cpp")
    file(CONFIGURE OUTPUT "${unit}" CONTENT "#include <${header}>\n")
    list(APPEND comap_header_units "${unit}")
  endforeach()
  add_library(comap_header_units OBJECT ${comap_header_units})
  target_link_libraries(comap_header_units PRIVATE ${COMAP_PROGRAM_LIBRARY} comap_warnings
                        $<$<BOOL:${COMAP_WITH_APRILTAG}>:apriltag::apriltag>)
  target_precompile_headers(comap_header_units PRIVATE <Eigen/Core> <Eigen/Geometry>)
  # A compile check, never linked or run: the sanitizers' instrumentation would only cost time.
  target_compile_options(comap_header_units PRIVATE -fno-sanitize=all)
endif()

add_executable(comap_tests main.cpp ${comap_test_sources})
target_precompile_headers(comap_tests PRIVATE <doctest/doctest.h> <Eigen/Core> <Eigen/Geometry> <algorithm> <cmath>
                          <limits> <random> <string> <vector>)
# main.cpp compiles doctest's implementation, which the precompiled doctest header has left out.
set_source_files_properties(main.cpp PROPERTIES SKIP_PRECOMPILE_HEADERS ON SKIP_UNITY_BUILD_INCLUSION ON)
# Unity batches: a batch instantiates and emits the templates its files share (Eigen's, doctest's,
# comap's) once, not once per file, which under the sanitizers is most of a file's compile time.
if(COMAP_TEST_UNITY_BATCH GREATER 0)
  set_target_properties(comap_tests PROPERTIES UNITY_BUILD ON UNITY_BUILD_BATCH_SIZE ${COMAP_TEST_UNITY_BATCH})
endif()
# (.ci/static-analysis reads the test files in groups of one translation unit each: their
# file-local helpers have distinct names, or live in support/.)
target_include_directories(comap_tests PRIVATE "${CMAKE_CURRENT_SOURCE_DIR}" "${PROJECT_SOURCE_DIR}")
target_link_libraries(comap_tests PRIVATE ${COMAP_PROGRAM_LIBRARY} comap_warnings doctest::doctest)
if(COMAP_WITH_APRILTAG)
  target_link_libraries(comap_tests PRIVATE apriltag::apriltag apriltag::apriltag-utils)
endif()
target_compile_definitions(comap_tests PRIVATE COMAP_SHARED_DATA_DIR="${COMAP_SHARED_DATA_DIR}")
target_compile_definitions(comap_tests PRIVATE COMAP_EXAMPLES_DIR="${PROJECT_SOURCE_DIR}/examples"
                                              COMAP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
include("${PROJECT_SOURCE_DIR}/cmake/comapTestSuites.cmake")
comap_add_suite_tests(comap_tests ${comap_test_sources})

# The layers point one way (README "Architecture"): no header includes a layer above its own.
add_test(NAME comap_layers COMMAND "${CMAKE_COMMAND}" "-DSOURCE_DIR=${PROJECT_SOURCE_DIR}"
                                   -P "${PROJECT_SOURCE_DIR}/cmake/check_layers.cmake")
