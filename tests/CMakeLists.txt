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
# The route tests' grid oracle (Theta* on a 2 cm grid in 24 rooms) takes 100 times as long under
# the sanitizers as without: compiled optimized and uninstrumented, in a unit of its own.
target_sources(comap_tests PRIVATE support/route_grid_oracle.cpp)
set_source_files_properties(support/route_grid_oracle.cpp PROPERTIES SKIP_UNITY_BUILD_INCLUSION ON SKIP_PRECOMPILE_HEADERS ON
                            COMPILE_OPTIONS "-O2;-fno-sanitize=all")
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

# The study's room with AprilTags (support/tag_room.hpp), rendered by comap-render-tag-room into
# pictures comap-tags reads, and comap-tags run on them (examples/comap_map_test_function.cmake).
if(COMAP_WITH_APRILTAG AND COMAP_BUILD_EXAMPLES)
  add_executable(comap-render-tag-room tools/render_tag_room.cpp)
  target_include_directories(comap-render-tag-room PRIVATE "${CMAKE_CURRENT_SOURCE_DIR}")
  target_link_libraries(comap-render-tag-room PRIVATE ${COMAP_PROGRAM_LIBRARY} comap_warnings apriltag::apriltag apriltag::apriltag-utils
                        PNG::PNG comap::turbojpeg)
  set(room "${CMAKE_CURRENT_BINARY_DIR}/tag_room")
  add_test(NAME comap_tags_render_room COMMAND comap-render-tag-room "${room}")
  set_tests_properties(comap_tags_render_room PROPERTIES FIXTURES_SETUP tag_room)
  include("${PROJECT_SOURCE_DIR}/examples/comap_map_test_function.cmake")
  set(camera --camera ${room}/camera.yaml --size 0.16 --mount 0,0,0.45)
  set(blue --robot bluenao=${room}/bluenao_0.pgm --robot bluenao=${room}/bluenao_1.pgm@-1.05
           --robot bluenao=${room}/bluenao_2.pgm@1.57 --robot bluenao=${room}/bluenao_3.pgm@-0.50)
  set(orange --robot orangenao=${room}/orangenao_0.pgm --robot orangenao=${room}/orangenao_1.pgm@1.31
             --robot orangenao=${room}/orangenao_2.pgm@-1.57)
  set(tags_tests "")
  macro(comap_tags_test name)
    comap_map_test(${name} PROGRAM comap-tags TEST_PREFIX comap_tags_ ${ARGN})
    list(APPEND tags_tests comap_tags_${name})
  endmacro()
  # Within 0.05 m and 0.03 rad of the truth (support/tag_room.hpp), the unknown tags within 0.05 m.
  comap_tags_test(maps_the_room EXIT 0 ARGS ${camera} --known ${room}/known_tags.csv ${blue} ${orange} --out map.csv --svg map.svg
                  FILE map.csv FILE_HAS "Robot,bluenao," "UnknownLandmark,114,"
                  STDERR_HAS "comap-tags: solver: ml (maximum likelihood, chosen by auto)" "wrote map.csv, map.svg" EXISTS map.svg)
  comap_tags_test(robots_and_tags_within_the_targets EXIT 0 ARGS ${camera} --known ${room}/known_tags.csv ${blue} ${orange}
                  ROBOT_NEAR bluenao:0.750:0.600:1.570:50:30 orangenao:1.800:0.400:1.570:50:30
                  LANDMARK_NEAR 84:1.160:0.840:50 107:0.000:0.500:50 108:1.230:0.400:50 112:1.230:0.650:50 114:2.400:0.300:50)
  # bluenao_1 sees one known tag (119) and one unknown (84).
  comap_tags_test(one_image_one_known_tag_localizes EXIT 0 ARGS ${camera} --known ${room}/known_tags.csv
                  --robot bluenao=${room}/bluenao_1.pgm@-1.05 ROBOT_NEAR bluenao:0.750:0.600:1.570:50:30
                  LANDMARK_NEAR 84:1.160:0.840:50 STDERR_HAS "bluenao_1.pgm (bluenao): 2 tag(s)")
  # 68 and 119 in bluenao_3 and in bluenao_0 and _1: fused; with bluenao_3's pan wrong by 0.1 rad
  # its views and the others' disagree, and are left out.
  comap_tags_test(views_of_one_tag_fused EXIT 0 ARGS ${camera} --known ${room}/known_tags.csv ${blue}
                  ROBOT_NEAR bluenao:0.750:0.600:1.570:50:30 STDERR_LACKS "disagree")
  comap_tags_test(views_that_disagree_left_out EXIT 0 ARGS ${camera} --known ${room}/known_tags.csv
                  --robot bluenao=${room}/bluenao_0.pgm --robot bluenao=${room}/bluenao_3.pgm@-0.40
                  STDERR_HAS "warning: robot 'bluenao': comap id 68: its views in ${room}/bluenao_0.pgm, ${room}/bluenao_3.pgm disagree")
  comap_tags_test(same_picture_twice EXIT 2 ARGS ${camera} --known ${room}/known_tags.csv
                  --robot bluenao=${room}/bluenao_0.pgm --robot bluenao=${room}/bluenao_0.pgm@0
                  STDERR_HAS "bluenao_0.pgm: given twice with pan 0")
  foreach(format orangenao_0.jpg orangenao_0.png orangenao_0_colour.ppm)
    comap_tags_test(reads_${format} EXIT 0 ARGS ${camera} --known ${room}/known_tags.csv --robot orangenao=${room}/formats/${format}
                    ROBOT_NEAR orangenao:1.800:0.400:1.570:50:30 STDERR_HAS "${format} (orangenao): 2 tag(s)")
  endforeach()
  comap_tags_test(truncated_jpeg EXIT 2 ARGS ${camera} --known ${room}/known_tags.csv --robot orangenao=${room}/formats/truncated.jpg
                  --out map.csv STDERR_HAS "truncated.jpg: a damaged JPEG: " NO_FILES map.csv STDOUT_EMPTY)
  comap_tags_test(truncated_png EXIT 2 ARGS ${camera} --known ${room}/known_tags.csv --robot orangenao=${room}/formats/truncated.png
                  --out map.csv STDERR_HAS "truncated.png: a damaged PNG: " NO_FILES map.csv STDOUT_EMPTY)
  comap_tags_test(robot_without_known_tags EXIT 1 ARGS ${camera} --known ${room}/known_tags.csv
                  --robot bluenao=${room}/bluenao_2.pgm@1.57 ${orange}
                  STDERR_HAS "robot 'bluenao' (${room}/bluenao_2.pgm) not localized" STDOUT_HAS "Robot,orangenao,")
  comap_tags_test(missing_image EXIT 2 ARGS ${camera} --known ${room}/known_tags.csv --robot bluenao=missing.pgm --out map.csv
                  STDERR_HAS "missing.pgm: cannot open file for reading" NO_FILES map.csv)
  comap_tags_test(truncated_image EXIT 2 ARGS ${camera} --known ${room}/known_tags.csv --robot bluenao=short.pgm --out map.csv
                  SETUP "write:short.pgm:P5\n640 480\n255\nabc" STDERR_HAS "short.pgm: truncated: 640x480 pixels need 307200 bytes"
                  NO_FILES map.csv STDOUT_EMPTY)
  comap_tags_test(plain_text_image EXIT 2 ARGS ${camera} --known ${room}/known_tags.csv --robot bluenao=plain.pgm
                  SETUP "write:plain.pgm:P2 2 2 255 0 0 0 0" STDERR_HAS "plain.pgm: a plain-text or 1-bit PNM (P2)")
  comap_tags_test(image_of_another_size EXIT 2 ARGS ${camera} --known ${room}/known_tags.csv --robot bluenao=small.pgm
                  SETUP "write:small.pgm:P5\n2 2\n255\nabcd" STDERR_HAS "small.pgm: 2x2 pixels, but ${room}/camera.yaml is calibrated for 640x480")
  comap_tags_test(header_on_one_line EXIT 2 ARGS ${camera} --known ${room}/known_tags.csv --robot bluenao=one_line.pgm
                  SETUP "write:one_line.pgm:P5 2 2 255 abcd" STDERR_HAS "one_line.pgm: a PNM header with more on its last line than the maximum value")
  comap_tags_test(header_with_a_tab EXIT 2 ARGS ${camera} --known ${room}/known_tags.csv --robot bluenao=tab.pgm
                  SETUP "write:tab.pgm:P5\n640\t480\n255\nabcd" STDERR_HAS "tab.pgm: a PNM header libapriltag cannot read")
  comap_tags_test(not_an_image EXIT 2 ARGS ${camera} --known ${room}/known_tags.csv --robot bluenao=known.csv
                  STDERR_HAS "known.csv: not a PNM, JPEG or PNG image")
  set(room_images --known ${room}/known_tags.csv ${blue} --size 0.16 --out map.csv)
  comap_tags_test(skewed_camera EXIT 2 ARGS --camera camera_skewed.yaml ${room_images}
                  STDERR_HAS "camera_skewed.yaml:5:3: camera_matrix: expected [fx, 0, cx, 0, fy, cy, 0, 0, 1] (no skew)" NO_FILES map.csv)
  comap_tags_test(fisheye_camera EXIT 2 ARGS --camera camera_fisheye.yaml ${room_images}
                  STDERR_HAS "camera_fisheye.yaml:8:19: distortion_model 'equidistant' is not supported" NO_FILES map.csv)
  comap_tags_test(broken_camera_yaml EXIT 2 ARGS --camera camera_broken.yaml ${room_images}
                  STDERR_HAS "camera_broken.yaml:6:17: end of sequence flow not found" NO_FILES map.csv)
  comap_tags_test(camera_without_matrix EXIT 2 ARGS --camera camera_no_k.yaml ${room_images}
                  STDERR_HAS "camera_no_k.yaml:1:1: missing 'camera_matrix'" NO_FILES map.csv)
  comap_tags_test(missing_camera EXIT 2 ARGS --camera nowhere.yaml ${room_images} STDERR_HAS "nowhere.yaml: cannot open file for reading")
  comap_tags_test(unknown_family EXIT 2 ARGS ${camera} --known ${room}/known_tags.csv ${blue} --family tag99h1
                  STDERR_HAS "comap-tags: unknown tag family 'tag99h1' (expected tag36h11, ")
  comap_tags_test(size_in_millimetres EXIT 2 ARGS --camera ${room}/camera.yaml --size 160 --known ${room}/known_tags.csv ${blue}
                  STDERR_HAS "a tag over 10 m? comap takes metres")
  comap_tags_test(pan_in_degrees EXIT 2 ARGS ${camera} --known ${room}/known_tags.csv --robot bluenao=${room}/bluenao_2.pgm@90
                  STDERR_HAS "PAN must be within [-pi, pi] rad (given in degrees?)")
  comap_tags_test(known_yaw_in_degrees EXIT 2 ARGS ${camera} --known known_tags_degrees.csv ${blue}
                  STDERR_HAS "known_tags_degrees.csv:2:14: yaw -90 is outside [-pi, pi]")
  set_tests_properties(${tags_tests} PROPERTIES FIXTURES_REQUIRED tag_room)
endif()

# The layers point one way (README "Architecture"): no header includes a layer above its own.
add_test(NAME comap_layers COMMAND "${CMAKE_COMMAND}" "-DSOURCE_DIR=${PROJECT_SOURCE_DIR}"
                                   -P "${PROJECT_SOURCE_DIR}/cmake/check_layers.cmake")
