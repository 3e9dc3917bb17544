# The tests on whole real datasets: every robot of MR.CLAM Dataset 7 over its 900 s, through the
# library (comap_data_tests) and through comap-mrclam. They are built header-only, as a user
# compiles comap, and meant for an optimized build (the bench preset, the `data` workflow): a
# sanitized -O0 build is 20 to 50 times slower on Eigen's code. Skipped without the shared data.
find_package(doctest REQUIRED)
find_package(CLI11 CONFIG REQUIRED)

file(GLOB comap_data_test_sources CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp")
add_executable(comap_data_tests "${CMAKE_CURRENT_SOURCE_DIR}/../main.cpp" ${comap_data_test_sources})
target_include_directories(comap_data_tests PRIVATE "${CMAKE_CURRENT_SOURCE_DIR}/..")
target_link_libraries(comap_data_tests PRIVATE comap::comap comap_warnings doctest::doctest)
target_compile_definitions(comap_data_tests PRIVATE COMAP_SHARED_DATA_DIR="${COMAP_SHARED_DATA_DIR}")
include("${PROJECT_SOURCE_DIR}/cmake/comapTestSuites.cmake")
comap_add_suite_tests(comap_data_tests ${comap_data_test_sources})
# What the data tests need, built by the `data` build preset (the benchmarks are not: the dev
# build compiles them, and they are run by hand, `cmake --workflow --preset bench`).
add_custom_target(comap_data)
add_dependencies(comap_data comap_data_tests)

# The tool end to end on Dataset 7, each run as README and docs show it: `comap-mrclam` built
# again from examples/comap_mrclam.cpp so that it is optimized here, checked by comap_map_test()
# (examples/comap_map_test_function.cmake).
set(dataset7 "${COMAP_SHARED_DATA_DIR}/mrclam/Dataset7")
if(EXISTS "${dataset7}/Barcodes.dat")
  include("${PROJECT_SOURCE_DIR}/examples/comap_map_test_function.cmake")
  add_executable(comap_data_mrclam "${PROJECT_SOURCE_DIR}/examples/comap_mrclam.cpp")
  target_include_directories(comap_data_mrclam PRIVATE "${PROJECT_SOURCE_DIR}/examples")
  target_link_libraries(comap_data_mrclam PRIVATE comap::comap comap_warnings CLI11::CLI11)
  add_dependencies(comap_data comap_data_mrclam)
  # The whole run of every robot, batch beside the EKF baseline, and the trajectories' picture.
  comap_map_test(mrclam_track PROGRAM comap_data_mrclam TEST_PREFIX comap_data_ EXIT 0
                 ARGS --track --dataset "${dataset7}" --format csv --svg track.svg FILE track.svg
                 FILE_HAS "class=\"legend\"" ">robot 5"
                 STDOUT_HAS "dataset,split,method,robots,samples,localized_fraction,pos_rmse_m,pos_median_m,pos_p90_m,heading_median_deg,coverage95,map_mapped,map_unknown,map_mean_m\nDataset7,A,batch,5,"
                            "\nDataset7,A,ekf,5,"
                 STDERR_HAS "commands carried out (split A): robot 1 0." "comap-mrclam: wrote track.svg\n")
  # The snapshots: the table, the map CSV and the picture (the ellipses only with --ellipses).
  comap_map_test(mrclam_csv PROGRAM comap_data_mrclam TEST_PREFIX comap_data_ EXIT 0
                 ARGS --dataset "${dataset7}" --format csv --svg map.svg --map-csv map.csv
                 FILE map.csv FILE_HAS "UnknownLandmark,7,"
                 STDOUT_HAS "dataset,split,solver,snapshots,localized,pos_median_m,pos_p90_m,heading_median_deg,coverage95,map_mapped,map_unknown,map_mean_m,robot1_map_mean_m\nDataset7,A,robust,1093,"
                 STDERR_HAS "comap-mrclam: wrote map.svg, map.csv\n")
  comap_map_test(mrclam_svg_ellipses PROGRAM comap_data_mrclam TEST_PREFIX comap_data_ EXIT 0
                 ARGS --dataset "${dataset7}" --svg map.svg --ellipses
                 FILE map.svg FILE_HAS "class=\"covariance\"" "class=\"legend\"" ">robot1: " ">robot5: "
                 "class=\"error-panel\"" "class=\"pose-error\"" ">robot, true pose</text>"
                 STDERR_HAS "comap-mrclam: wrote map.svg\n")
  add_test(NAME comap_data_mrclam_svg_without_ellipses COMMAND comap_data_mrclam --dataset "${dataset7}" --svg -)
  set_tests_properties(comap_data_mrclam_svg_without_ellipses PROPERTIES
                       PASS_REGULAR_EXPRESSION "class=\"error-panel\""
                       FAIL_REGULAR_EXPRESSION "class=\"covariance\";% ellipse<;snapshots +2\\+ known;cannot ")
  comap_map_test(mrclam_noise_from PROGRAM comap_data_mrclam TEST_PREFIX comap_data_ EXIT 0
                 ARGS --dataset "${dataset7}" --noise-from "${dataset7}" --split B --solver ml --format csv
                 STDOUT_HAS "\nDataset7,B,ml,1093," STDERR_EMPTY)
  comap_map_test(mrclam_calibrate PROGRAM comap_data_mrclam TEST_PREFIX comap_data_ EXIT 0
                 ARGS --calibrate --dataset "${dataset7}" --svg noise.svg FILE noise.svg FILE_HAS "class=\"fit\""
                 STDOUT_HAS "range sigma")
endif()
