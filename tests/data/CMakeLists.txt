# The tests on whole real datasets: every robot of MR.CLAM Dataset 7 over its 900 s, through the
# library (comap_data_tests) and through comap-mrclam. They are built header-only, as a user
# compiles comap, and meant for an optimized build (the bench preset, the `data` workflow): a
# sanitized -O0 build is 20 to 50 times slower on Eigen's code. Skipped without the shared data.
find_package(doctest REQUIRED)
find_package(CLI11 CONFIG REQUIRED)

add_executable(comap_data_tests "${CMAKE_CURRENT_SOURCE_DIR}/../main.cpp" mrclam_tracking_test.cpp)
target_include_directories(comap_data_tests PRIVATE "${CMAKE_CURRENT_SOURCE_DIR}/..")
target_link_libraries(comap_data_tests PRIVATE comap::comap comap_warnings doctest::doctest)
target_compile_definitions(comap_data_tests PRIVATE COMAP_SHARED_DATA_DIR="${COMAP_SHARED_DATA_DIR}")
add_test(NAME comap_data_tests COMMAND comap_data_tests --no-intro --no-version)

# The tool end to end on Dataset 7: `comap-mrclam --track`, the table the README shows and its
# picture. A build of its own from examples/comap_mrclam.cpp, so that it is optimized here.
set(dataset7 "${COMAP_SHARED_DATA_DIR}/mrclam/Dataset7")
if(EXISTS "${dataset7}/Barcodes.dat")
  add_executable(comap_data_mrclam "${PROJECT_SOURCE_DIR}/examples/comap_mrclam.cpp")
  target_include_directories(comap_data_mrclam PRIVATE "${PROJECT_SOURCE_DIR}/examples")
  target_link_libraries(comap_data_mrclam PRIVATE comap::comap comap_warnings CLI11::CLI11)
  set(work "${CMAKE_CURRENT_BINARY_DIR}/mrclam_track")
  file(MAKE_DIRECTORY "${work}")
  add_test(NAME comap_data_mrclam_track
           COMMAND comap_data_mrclam --track --dataset "${dataset7}" --format csv --svg track.svg
           WORKING_DIRECTORY "${work}")
  set_tests_properties(comap_data_mrclam_track PROPERTIES PASS_REGULAR_EXPRESSION
    "dataset,split,method,robots,samples,localized_fraction,pos_rmse_m,pos_median_m,pos_p90_m,heading_median_deg,coverage95,map_mapped,map_unknown,map_mean_m\nDataset7,A,batch,5,[^\n]*\nDataset7,A,ekf,5,")
  # The picture was written whole: its legend names every robot.
  add_test(NAME comap_data_mrclam_track_svg COMMAND "${CMAKE_COMMAND}" -E cat "${work}/track.svg")
  set_tests_properties(comap_data_mrclam_track_svg PROPERTIES DEPENDS comap_data_mrclam_track
                       PASS_REGULAR_EXPRESSION "class=\"legend\".*>robot 5.*</svg>")
endif()
