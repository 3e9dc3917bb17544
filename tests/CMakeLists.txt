find_package(doctest REQUIRED)
include(doctest)

file(GLOB_RECURSE comap_test_sources CONFIGURE_DEPENDS
  "${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp")

# Each public header compiles on its own: one generated translation unit per header. A compile
# check only, so the sanitizer build leaves it to the dev build (COMAP_TEST_HEADER_UNITS off).
set(comap_header_units "")
if(COMAP_TEST_HEADER_UNITS)
  file(GLOB_RECURSE comap_public_headers CONFIGURE_DEPENDS
    RELATIVE "${PROJECT_SOURCE_DIR}/include" "${PROJECT_SOURCE_DIR}/include/comap/*.hpp")
  # The instance headers define instances (comap_test_instances compiles them once).
  list(FILTER comap_public_headers EXCLUDE REGEX "/instantiate\\.hpp$")
  foreach(header IN LISTS comap_public_headers)
    string(MAKE_C_IDENTIFIER "${header}" unit_name)
    set(unit "${CMAKE_CURRENT_BINARY_DIR}/header_units/${unit_name}.cpp")
    file(CONFIGURE OUTPUT "${unit}" CONTENT "#include <${header}>\n")
    list(APPEND comap_header_units "${unit}")
  endforeach()
endif()

add_executable(comap_tests main.cpp ${comap_test_sources} ${comap_header_units})
# Every comap template the tests call for float and double is compiled once, in these four units.
comap_add_instances(comap_test_instances LAYERS core map io sim)
target_link_libraries(comap_test_instances PRIVATE comap_warnings)

# The test files that instantiate the shared map, the simulator or the solvers compile in three
# unity groups, so each group instantiates those templates (Eigen's sparse Cholesky among them)
# once instead of once per file: 941 s of Debug compiling become 340 s. Both the dev and the asan
# builds are unoptimized (-O0): with the sanitizers at -O2 -g, GCC 12 spent over 10 minutes and
# 6 GB on shared_map_test.cpp alone, and far longer on a group.
function(comap_unity_group name)
  list(TRANSFORM ARGN PREPEND "${CMAKE_CURRENT_SOURCE_DIR}/")
  set_source_files_properties(${ARGN} PROPERTIES UNITY_GROUP "${name}")
endfunction()
comap_unity_group(maps map/shared_map_test.cpp core/area_test.cpp io/map_csv_test.cpp io/svg_map_test.cpp
                  adapters/naoqi_simulated_test.cpp)
comap_unity_group(simulation sim/experiment_test.cpp sim/pipeline_test.cpp accuracy/estimation_accuracy_test.cpp
                  io/mrclam_evaluation_test.cpp core/study_pose_solver_test.cpp)
comap_unity_group(solvers error_catalogue_test.cpp map/joint_solver_test.cpp core/crlb_test.cpp core/ml_pose_solver_test.cpp
                  core/robust_pose_solver_test.cpp core/pose_estimate_test.cpp core/pose_solver_test.cpp)
if(COMAP_UNITY_TESTS)
  set_target_properties(comap_tests PROPERTIES UNITY_BUILD ON UNITY_BUILD_MODE GROUP)
endif()
target_include_directories(comap_tests PRIVATE "${CMAKE_CURRENT_SOURCE_DIR}")
target_link_libraries(comap_tests PRIVATE comap_test_instances comap_warnings doctest::doctest)
target_compile_definitions(comap_tests PRIVATE COMAP_SHARED_DATA_DIR="${COMAP_SHARED_DATA_DIR}")
target_compile_definitions(comap_tests PRIVATE COMAP_EXAMPLES_DIR="${PROJECT_SOURCE_DIR}/examples"
                                              COMAP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
doctest_discover_tests(comap_tests)

# The layers point one way (README "Architecture"): no header includes a layer above its own.
add_test(NAME comap_layers COMMAND "${CMAKE_COMMAND}" "-DSOURCE_DIR=${PROJECT_SOURCE_DIR}"
                                   -P "${PROJECT_SOURCE_DIR}/cmake/check_layers.cmake")
