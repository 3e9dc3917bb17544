# The examples build inside comap's tree or, as a consumer would, against an installed comap:
#   cmake -S examples -B build-examples -DCMAKE_PREFIX_PATH=<prefix>
cmake_minimum_required(VERSION 3.25)
project(comap_examples LANGUAGES CXX)

if(PROJECT_IS_TOP_LEVEL)
  option(COMAP_WITH_NAOQI "Build examples/naoqi against the NAOqi SDK (libqi); fails if not found" OFF)
  option(COMAP_WITH_APRILTAG "Build comap-tags (libapriltag, yaml-cpp); fails if not found" OFF)
  if(COMAP_WITH_APRILTAG)
    find_package(apriltag CONFIG REQUIRED)
    include("${CMAKE_CURRENT_SOURCE_DIR}/../cmake/comapImageLibraries.cmake")
  endif()
  option(COMAP_EXTERN_TEMPLATES "Compile comap's heavy templates once, in comap_instances (comap_add_instances)" ON)
  set(COMAP_INSTANCE_LAYERS core map io sim CACHE STRING "The layers whose instances comap_instances compiles")
  find_package(comap CONFIG REQUIRED)
  enable_testing()
  add_library(comap_warnings INTERFACE)
  target_compile_options(comap_warnings INTERFACE -Wall -Wextra -Wpedantic)
  # As a consumer would: comap's heavy templates compiled once, by the function comap installs.
  if(COMAP_EXTERN_TEMPLATES)
    comap_add_instances(comap_instances LAYERS ${COMAP_INSTANCE_LAYERS})
    set(COMAP_PROGRAM_LIBRARY comap_instances)
  else()
    set(COMAP_PROGRAM_LIBRARY comap::comap)
  endif()
endif()
# The tools' command lines (command_line.hpp); the library itself never needs CLI11.
find_package(CLI11 CONFIG REQUIRED)

add_executable(comap-demo comap_demo.cpp)
target_link_libraries(comap-demo PRIVATE ${COMAP_PROGRAM_LIBRARY} comap_warnings CLI11::CLI11)
add_test(NAME comap_demo_run COMMAND comap-demo WORKING_DIRECTORY "${CMAKE_CURRENT_BINARY_DIR}")
# (comap-demo's command line is tested below, with comap_map_test.)

add_executable(comap-usage usage.cpp)
target_link_libraries(comap-usage PRIVATE ${COMAP_PROGRAM_LIBRARY} comap_warnings)
add_test(NAME comap_usage_run COMMAND comap-usage)

add_executable(comap-map comap_map.cpp)
target_link_libraries(comap-map PRIVATE ${COMAP_PROGRAM_LIBRARY} comap_warnings CLI11::CLI11)

# comap-tags: comap-map from AprilTag images (libapriltag; yaml-cpp reads the camera_info, libpng
# and TurboJPEG the images). Its tests run on rendered images, in tests/CMakeLists.txt beside
# the renderer.
if(COMAP_WITH_APRILTAG)
  find_package(yaml-cpp CONFIG REQUIRED)
  add_executable(comap-tags comap_tags.cpp)
  target_link_libraries(comap-tags PRIVATE ${COMAP_PROGRAM_LIBRARY} comap_warnings CLI11::CLI11 apriltag::apriltag
                      apriltag::apriltag-utils yaml-cpp PNG::PNG comap::turbojpeg)
endif()

# comap_map_test(): a tool run on the fixtures in data/tests, checked (comap_map_test_function.cmake).
include("${CMAKE_CURRENT_SOURCE_DIR}/comap_map_test_function.cmake")

set(two_robots --known known.csv --robot bluenao=blue.csv --robot orangenao=orange.csv)
comap_map_test(two_robots_ml EXIT 0 ARGS ${two_robots} --solver ml STDOUT expected_map.csv
               STDERR_HAS "comap-map: solver: ml (maximum likelihood)\ncomap-map: wrote standard output\n")
comap_map_test(with_std EXIT 0 ARGS ${two_robots} --solver ml --with-std STDOUT expected_map_with_std.csv)
comap_map_test(joint_with_std EXIT 0 ARGS ${two_robots} --joint --with-std STDOUT_HAS "SigmaX" "Robot,orangenao,1.800,0.400,1.570,")
set(three_robots ${two_robots} --robot violetnao=violet.csv)
comap_map_test(joint_localizes_through_mapped_marks EXIT 0 ARGS ${three_robots} --joint
               STDOUT expected_map_with_violet.csv
               STDERR_HAS "comap-map: solver: joint (every robot and unknown landmark in one estimate)\ncomap-map: wrote standard output\n")
comap_map_test(default_solves_jointly_when_robots_share_a_mark EXIT 0 ARGS ${three_robots}
               STDOUT expected_map_with_violet.csv
               STDERR_HAS "comap-map: solver: joint (every robot and unknown landmark in one estimate, chosen by auto)")
comap_map_test(default_solves_alone_when_robots_share_nothing EXIT 0 ARGS --known known.csv --robot bluenao=blue.csv
               STDERR_HAS "comap-map: solver: ml (maximum likelihood, chosen by auto)")
comap_map_test(joint_unreachable_robot EXIT 1
               ARGS --known known.csv --robot bluenao=blue.csv --robot greynao=grey.csv --joint --out map.csv
               FILE map.csv FILE_SAME expected_map_without_grey.csv
               STDERR_HAS "robot 'greynao' (grey.csv) not localized: fewer than 2 known landmarks seen, and the joint solve cannot reach it")
comap_map_test(alone_a_robot_with_one_known_landmark_is_not_localized EXIT 1 ARGS ${three_robots} --solver ml
               STDERR_HAS "violetnao" STDOUT_HAS "Robot,bluenao")
comap_map_test(out_file EXIT 0 ARGS ${two_robots} --out map.csv STDOUT_EMPTY
               FILE map.csv FILE_SAME expected_map.csv NO_FILES "*.tmp*" STDERR_HAS "comap-map: wrote map.csv\n")
comap_map_test(svg_file EXIT 0 ARGS ${two_robots} --svg map.svg STDOUT expected_map.csv
               FILE map.svg FILE_HAS "<svg" "bluenao" "orangenao" "</svg>" NO_FILES "*.tmp*"
               STDERR_HAS "comap-map: wrote standard output, map.svg\n")
comap_map_test(out_dash_is_standard_output EXIT 0 ARGS ${two_robots} --out - STDOUT expected_map.csv
               NO_FILES "-" "*.tmp*" STDERR_HAS "comap-map: wrote standard output\n")
comap_map_test(out_through_a_symbolic_link EXIT 0 ARGS ${two_robots} --out latest.csv --svg maps/latest.svg
               SETUP "mkdir:maps" "write:maps/run1.csv:old" "symlink:latest.csv:maps/run1.csv"
                     "symlink:maps/latest.svg:run1.svg"
               FILE maps/run1.csv FILE_SAME expected_map.csv IS_SYMLINK latest.csv maps/latest.svg
               EXISTS maps/run1.svg NO_FILES "*.tmp*" "maps/*.tmp*" STDOUT_EMPTY
               STDERR_HAS "comap-map: wrote latest.csv, maps/latest.svg\n")
comap_map_test(output_in_a_missing_folder_writes_nothing EXIT 3
               ARGS ${two_robots} --out out.csv --svg missing-dir/x.svg
               NO_FILES out.csv "*.tmp*" STDOUT_EMPTY
               STDERR_HAS "comap-map: cannot write missing-dir/x.svg (No such file or directory); nothing written\n")
comap_map_test(svg_and_csv_both_to_standard_output EXIT 2 ARGS ${two_robots} --svg - STDOUT_EMPTY
               STDERR_HAS "'--svg -' and the map CSV would both go to standard output: give '--out FILE'")
comap_map_test(known_file_without_landmarks EXIT 2 ARGS --known known_empty.csv --robot bluenao=blue.csv
               --robot orangenao=orange.csv --out map.csv
               STDERR_HAS "known_empty.csv:2: no known landmarks in the file\n" STDERR_LACKS "robot" NO_FILES map.csv
               STDOUT_EMPTY)
comap_map_test(bearing_in_degrees EXIT 2 ARGS --known known.csv --robot nao=degrees.csv STDOUT_EMPTY
               STDERR_HAS "degrees.csv:4:6: bearing 25 is outside [-pi, pi]: given in degrees? comap takes radians (25 deg = 0.436332 rad)")
# Two known marks seen 0.5 m farther apart than the map has them: the fit test refuses the robot
# and says by how much.
comap_map_test(stretched_pair_fails_the_fit_test EXIT 1 ARGS --known stretched_known.csv --robot r=stretched.csv
               STDERR_HAS "comap-map: robot 'r' (stretched.csv) not localized: observations inconsistent"
                          "landmarks 3 and 7 are 2.50 m apart as seen, 2.00 m in the map (0.50 m more); chi-square 50.0 > 10.8 (1 dof)"
                          "(it sees 2: 3, 7); left out of the map")
# --out to a FIFO: written through to its reader, not replaced (a POSIX shell script: the reader
# must run beside comap-map).
find_program(COMAP_SHELL sh)
find_program(COMAP_MKFIFO mkfifo)
if(COMAP_SHELL AND COMAP_MKFIFO)
  add_test(NAME comap_map_out_to_a_fifo
           COMMAND "${COMAP_SHELL}" "${CMAKE_CURRENT_SOURCE_DIR}/comap_map_fifo_test.sh" "$<TARGET_FILE:comap-map>"
                   "${CMAKE_CURRENT_SOURCE_DIR}/data/tests" "${CMAKE_CURRENT_BINARY_DIR}/comap_map_tests/out_to_a_fifo")
  set_tests_properties(comap_map_out_to_a_fifo PROPERTIES TIMEOUT 60)
endif()
# The range-bearing sample (data/scout_range_bearing.csv, made for a robot at 1.20, 0.90, 1.40 rad).
comap_map_test(range_bearing_sample EXIT 0
               ARGS --known "${CMAKE_CURRENT_SOURCE_DIR}/data/known.csv"
                    --robot "scout=${CMAKE_CURRENT_SOURCE_DIR}/data/scout_range_bearing.csv"
               ROBOT_NEAR "scout:1.200:0.900:1.400:5:5" STDOUT_HAS "\nUnknownLandmark,84," "\nUnknownLandmark,107,")
foreach(solver robust closed pairwise joint auto)
  comap_map_test(${solver}_solver_maps_noise_free_data EXIT 0 ARGS ${two_robots} --solver=${solver} STDOUT expected_map.csv)
endforeach()
comap_map_test(robot_sees_one_known_landmark EXIT 1
               ARGS --known known.csv --robot bluenao=blue.csv --robot greynao=grey.csv --out map.csv
               FILE map.csv FILE_SAME expected_map_without_grey.csv
               STDERR_HAS "comap-map: robot 'greynao' (grey.csv) not localized: fewer than 2 known landmarks seen (it sees 1: 68)")
comap_map_test(missing_file EXIT 2 ARGS --known known.csv --robot bluenao=no_such.csv --out map.csv
               STDERR_HAS "no_such.csv: cannot open file for reading" STDOUT_EMPTY NO_FILES map.csv map.csv.tmp)
comap_map_test(unknown_column EXIT 2 ARGS --known known.csv --robot bluenao=bad_column.csv
               STDERR_HAS "bad_column.csv:1:8: unknown column 'z'" STDOUT_EMPTY)
comap_map_test(non_numeric_field EXIT 2 ARGS --known known.csv --robot bluenao=bad_number.csv --out map.csv
               STDERR_HAS "bad_number.csv:3:9: y is not a number: 'zero'" STDOUT_EMPTY NO_FILES map.csv)
comap_map_test(duplicate_observed_id EXIT 2 ARGS --known known.csv --robot bluenao=duplicate_id.csv
               STDERR_HAS "duplicate_id.csv:4:1: landmark id 68 is observed twice (first on line 2)" STDOUT_EMPTY)
comap_map_test(duplicate_known_id EXIT 2 ARGS --known known_duplicate.csv --robot bluenao=blue.csv
               STDERR_HAS "known_duplicate.csv:4:1: landmark id 119 is used twice (first on line 3)" STDOUT_EMPTY)
comap_map_test(duplicate_robot_name EXIT 2 ARGS --known known.csv --robot nao=blue.csv --robot nao=orange.csv
               STDERR_HAS "robot name 'nao' given twice" STDOUT_EMPTY)
comap_map_test(bad_option EXIT 2 ARGS ${two_robots} --frobnicate
               STDERR_HAS "comap-map: unknown option '--frobnicate'" "Try 'comap-map --help'." STDOUT_EMPTY)
comap_map_test(bad_solver EXIT 2 ARGS ${two_robots} --solver best
               STDERR_HAS "unknown solver 'best' (expected auto, joint, ml, closed, pairwise or robust)" STDOUT_EMPTY)
comap_map_test(missing_known EXIT 2 ARGS --robot bluenao=blue.csv STDERR_HAS "missing '--known FILE'" STDOUT_EMPTY)
comap_map_test(help EXIT 0 ARGS --help STDOUT_HAS "Usage: comap-map --known FILE --robot NAME=FILE"
               "Exit status:" "sigma_range" "correlation" STDERR_EMPTY NO_FILES "*.svg" map.csv)

# comap-demo's command line: --help and a bad option write nothing; --out-dir picks the folder.
comap_map_test(demo_help PROGRAM comap-demo EXIT 0 ARGS --help STDOUT_HAS "Usage: comap-demo" "--out-dir DIR"
               STDERR_EMPTY NO_FILES "demo.*")
comap_map_test(demo_bad_option PROGRAM comap-demo EXIT 2 ARGS --bogus STDOUT_EMPTY NO_FILES "demo.*"
               STDERR_HAS "comap-demo: unknown option '--bogus'" "Try 'comap-demo --help'.")
comap_map_test(demo_out_dir PROGRAM comap-demo EXIT 0 ARGS --out-dir sub SETUP "mkdir:sub"
               FILE sub/demo.csv FILE_HAS "Type,ID,X,Y,Orientation\nRobot,bluenao," EXISTS sub/demo.svg
               NO_FILES "demo.*" "sub/*.tmp*" STDOUT_HAS "comap demo:"
               STDERR_HAS "comap-demo: solvers: pairwise (the study's), then ml" "comap-demo: wrote sub/demo.csv, sub/demo.svg\n")
comap_map_test(demo_missing_out_dir PROGRAM comap-demo EXIT 1 ARGS --out-dir no-such-dir NO_FILES "demo.*" "no-such-dir"
               STDERR_HAS "comap-demo: cannot write no-such-dir/demo.csv (No such file or directory); nothing written")

# The study's four experiments as Monte Carlo runs (README: "Reproducing the study").
add_executable(comap-experiments comap_experiments.cpp)
target_link_libraries(comap-experiments PRIVATE ${COMAP_PROGRAM_LIBRARY} comap_warnings CLI11::CLI11)
add_test(NAME comap_experiments_run COMMAND comap-experiments --trials 20)
comap_map_test(experiments_csv PROGRAM comap-experiments EXIT 0
               ARGS --trials 5 --format csv --scenario "${CMAKE_CURRENT_SOURCE_DIR}/scenarios/study_exp2.csv"
               STDOUT_HAS "scenario,method,trials,all_m,robot_position_m,robot_heading_rad,unknown_m,localized,placed\nstudy_exp2,pairwise,5,"
               STDERR_HAS "comap-experiments: solvers: pairwise, ml, robust")
comap_map_test(experiments_help PROGRAM comap-experiments EXIT 0 ARGS --help STDOUT_HAS "usage: comap-experiments"
               "localized,placed" STDERR_EMPTY)
comap_map_test(experiments_bad_option PROGRAM comap-experiments EXIT 2 ARGS --bogus STDOUT_EMPTY
               STDERR_HAS "comap-experiments: unknown option '--bogus'")
comap_map_test(experiments_walking PROGRAM comap-experiments EXIT 0 ARGS --walking --trials 10 --format csv
               STDOUT_HAS "scenario,trials,stops,stops_missing,position_rmse_m,position_crlb_m,heading_rmse_rad,heading_crlb_rad,mean_nees,unknown_placed,unknown_missing,unknown_mean_m\n"
                          "study experiment 1, walking" STDERR_EMPTY)
comap_map_test(experiments_walking_with_scenario PROGRAM comap-experiments EXIT 2 ARGS --walking --scenario x.csv
               STDOUT_EMPTY STDERR_HAS "--walking walks the study's room: it takes no --scenario")
add_test(NAME comap_experiments_bad_scenario COMMAND comap-experiments --scenario no-such-file.csv)
set_tests_properties(comap_experiments_bad_scenario PROPERTIES WILL_FAIL TRUE)

# The layout planner: a heat map of the predicted position sigma over the area.
add_executable(comap-plan comap_plan.cpp)
target_link_libraries(comap-plan PRIVATE ${COMAP_PROGRAM_LIBRARY} comap_warnings CLI11::CLI11)
add_test(NAME comap_plan_run
  COMMAND comap-plan "${CMAKE_CURRENT_SOURCE_DIR}/scenarios/study_exp1.csv" --out plan_exp1.svg --cell 0.1
  WORKING_DIRECTORY "${CMAKE_CURRENT_BINARY_DIR}")
set_tests_properties(comap_plan_run PROPERTIES PASS_REGULAR_EXPRESSION "bluenao +at \\(0.75, 0.60, 1.57\\): 0.0[0-9]+ m")
add_test(NAME comap_plan_no_scenario COMMAND comap-plan --cell 0.1)
set_tests_properties(comap_plan_no_scenario PROPERTIES WILL_FAIL TRUE)
comap_map_test(plan_writes_svg PROGRAM comap-plan EXIT 0
               ARGS "${CMAKE_CURRENT_SOURCE_DIR}/scenarios/study_exp1.csv" --out plan.svg --cell 0.1
               FILE plan.svg FILE_HAS "class=\"cell\"" "class=\"legend\"" ">robot, heading</text>"
               ">known landmark</text>" ">unknown landmark</text>" NO_FILES "*.tmp*"
               STDOUT_HAS "bluenao" STDERR_HAS "comap-plan: wrote plan.svg\n")
comap_map_test(plan_unwritable_svg PROGRAM comap-plan EXIT 3
               ARGS "${CMAKE_CURRENT_SOURCE_DIR}/scenarios/study_exp1.csv" --out missing-dir/plan.svg --cell 0.1
               STDERR_HAS "comap-plan: cannot write missing-dir/plan.svg (No such file or directory); nothing written")
comap_map_test(plan_help PROGRAM comap-plan EXIT 0 ARGS --help STDOUT_HAS "usage: comap-plan SCENARIO.csv"
               STDERR_EMPTY NO_FILES "*.svg")
comap_map_test(plan_bad_option PROGRAM comap-plan EXIT 2 ARGS --bogus STDOUT_EMPTY NO_FILES "*.svg"
               STDERR_HAS "comap-plan: unknown option '--bogus'" "Try 'comap-plan --help'.")

# comap-route: routes round the walls of a scenario. The lengths are worked by hand in
# tests/map/route_planner_test.cpp (the dividing wall of the study's room, clearance 0.26 m).
add_executable(comap-route comap_route.cpp)
target_link_libraries(comap-route PRIVATE ${COMAP_PROGRAM_LIBRARY} comap_warnings CLI11::CLI11)
set(study "${CMAKE_CURRENT_SOURCE_DIR}/scenarios/study_exp1.csv")
# The study's room with one robot (the other would stand on the goal: robots are obstacles).
set(room_walls "Type,ID,X,Y,Heading\nWall,0,0,2.4,0\nWall,2.4,0,2.4,2.4\nWall,2.4,2.4,0,2.4\nWall,0,2.4,0,0\nWall,1.16,0,1.16,1\nWall,1.16,1,1.23,1\nWall,1.23,1,1.23,0\n")
comap_map_test(route_to_a_point PROGRAM comap-route EXIT 0 ARGS blue.csv --robot bluenao --to 1.8,0.4
               SETUP "write:blue.csv:${room_walls}Robot,bluenao,0.75,0.60,1.57"
               STDOUT_HAS "blue: bluenao to (1.800, 0.400), clearance 0.260 m\nroute: 1.984 m, 5 pieces"
               "arc (0.914, 1.083) -> (1.160, 1.260) 0.323 m round (1.160, 1.000), clockwise"
               "leg (1.160, 1.260) -> (1.230, 1.260) 0.070 m" "ends at (1.800, 0.400)" STDERR_EMPTY)
comap_map_test(route_back PROGRAM comap-route EXIT 0 ARGS orange.csv --robot orangenao --to 0.75,0.6 --heading 1.5708
               SETUP "write:orange.csv:${room_walls}Robot,orangenao,1.80,0.40,1.57"
               STDOUT_HAS "route: 1.984 m, 5 pieces" "round (1.230, 1.000), counter-clockwise"
               "ends at (0.750, 0.600), heading 1.571 rad")
comap_map_test(route_robots_are_obstacles PROGRAM comap-route EXIT 1 ARGS ${study} --robot bluenao --to 1.8,0.45 STDOUT_EMPTY
               STDERR_HAS "comap-route: no route for bluenao to (1.800, 0.450): orangenao in the way (without the other robots there is a route); nothing written")
# b stands on the line from a to (2.5, 1.5): round the top of its 0.42 m square, 2 x 0.775 m of
# tangents to the circles round its corners, 2 x 0.151 m of arc and 0.42 m along it (worked by hand).
comap_map_test(route_round_a_robot PROGRAM comap-route EXIT 0 ARGS two.csv --robot a --to 2.5,1.5
               SETUP "write:two.csv:Type,ID,X,Y,Heading\nWall,0,0,3,0\nWall,3,0,3,3\nWall,3,3,0,3\nWall,0,3,0,0\nRobot,a,0.5,1.5,0\nRobot,b,1.5,1.5,0"
               STDOUT_HAS "two: a to (2.500, 1.500), clearance 0.260 m, round b\nroute: 2.273 m, 5 pieces")
comap_map_test(route_to_a_robot PROGRAM comap-route EXIT 0 ARGS ${study} --robot bluenao --to-robot orangenao --svg route.svg
               STDOUT_HAS "bluenao to orangenao at (1.800, 0.400)" "route: 1.514 m, 5 pieces" "ends at (1.600, 0.825), heading -1.131 rad"
               "moveTo(0, 0, -0.3258)    turn -18.7 deg" "moveTo(0.5651, 0, 0)    walk 0.565 m"
               FILE route.svg FILE_HAS "<svg" "route-arc" "clearance" "</svg>" NO_FILES "*.tmp*" STDERR_HAS "comap-route: wrote route.svg\n")
comap_map_test(route_to_the_other_robot PROGRAM comap-route EXIT 0 ARGS ${study} --robot orangenao --to-robot bluenao
               STDOUT_HAS "route: 1.514 m, 5 pieces")
comap_map_test(route_to_a_landmark PROGRAM comap-route EXIT 0 ARGS ${study} --robot bluenao --to-landmark 68
               STDOUT_HAS "bluenao to landmark 68 at (1.110, 2.400)" "route: 1.349 m, 1 pieces" "ends at (1.110, 1.900), heading 1.571 rad")
comap_map_test(route_to_a_landmark_a_robot_stands_at PROGRAM comap-route EXIT 1 ARGS ${study} --robot bluenao --to-landmark 108
               STDERR_HAS "no route for bluenao to landmark 108 at (1.230, 0.400): orangenao in the way")
comap_map_test(route_svg_to_standard_output PROGRAM comap-route EXIT 0 ARGS ${study} --robot bluenao --to-robot orangenao --svg -
               STDOUT_HAS "<svg" "</svg>" STDERR_HAS "route: 1.514 m" "comap-route: wrote standard output")
comap_map_test(route_unsure_robot_keeps_farther PROGRAM comap-route EXIT 0
               ARGS ${study} --robot bluenao --to-robot orangenao --sigma 0.02 STDOUT_HAS "clearance 0.300 m")
comap_map_test(route_goal_in_a_wall PROGRAM comap-route EXIT 1 ARGS ${study} --robot bluenao --to 1.2,0.5 --svg route.svg
               STDOUT_EMPTY NO_FILES "route.svg"
               STDERR_HAS "comap-route: no route for bluenao to (1.200, 0.500): the goal is 0.030 m from the wall (1.230, 1.000)-(1.230, 0.000), within the clearance 0.260 m; nothing written")
comap_map_test(route_too_wide PROGRAM comap-route EXIT 1 ARGS ${study} --robot bluenao --to-robot orangenao --radius 0.4
               STDERR_HAS "comap-route: no route for bluenao" "within the clearance 0.450 m")
comap_map_test(route_bad_scenario PROGRAM comap-route EXIT 2 ARGS bad.csv --robot bluenao --to 1,1 STDOUT_EMPTY
               SETUP "write:bad.csv:Type,ID,X,Y,Heading\nWall,0,0,two,0\n" STDERR_HAS "bad.csv:2:")
comap_map_test(route_unknown_robot PROGRAM comap-route EXIT 2 ARGS ${study} --robot rednao --to 1,1 STDOUT_EMPTY
               STDERR_HAS "no robot 'rednao' (robots: bluenao, orangenao)")
comap_map_test(route_unknown_landmark PROGRAM comap-route EXIT 2 ARGS ${study} --robot bluenao --to-landmark 999 STDOUT_EMPTY
               STDERR_HAS "no landmark 999")
comap_map_test(route_to_itself PROGRAM comap-route EXIT 2 ARGS ${study} --robot bluenao --to-robot bluenao STDERR_HAS "the robot itself")
comap_map_test(route_two_goals PROGRAM comap-route EXIT 2 ARGS ${study} --robot bluenao --to 1,1 --to-robot orangenao
               STDERR_HAS "give one goal")
comap_map_test(route_bad_point PROGRAM comap-route EXIT 2 ARGS ${study} --robot bluenao --to 1,abc
               STDERR_HAS "--to wants X,Y in metres")
comap_map_test(route_radius_in_centimetres PROGRAM comap-route EXIT 2 ARGS ${study} --robot bluenao --to 1,1 --radius 21
               STDERR_HAS "--radius wants metres in (0, 5], got '21'")
comap_map_test(route_heading_in_degrees PROGRAM comap-route EXIT 2 ARGS ${study} --robot bluenao --to 1,1 --heading 90
               STDERR_HAS "--heading wants radians")
comap_map_test(route_unwritable_svg PROGRAM comap-route EXIT 3 ARGS ${study} --robot bluenao --to-robot orangenao --svg missing-dir/r.svg
               STDERR_HAS "comap-route: cannot write missing-dir/r.svg (No such file or directory); nothing written")
comap_map_test(route_help PROGRAM comap-route EXIT 0 ARGS --help STDOUT_HAS "usage: comap-route SCENARIO.csv" STDERR_EMPTY)

# The MR.CLAM evaluation.
add_executable(comap-mrclam comap_mrclam.cpp)
target_link_libraries(comap-mrclam PRIVATE ${COMAP_PROGRAM_LIBRARY} comap_warnings CLI11::CLI11)
set(bad_dataset "${CMAKE_CURRENT_SOURCE_DIR}/data/mrclam_malformed")
comap_map_test(mrclam_help PROGRAM comap-mrclam EXIT 0 ARGS --help STDOUT_HAS "Usage: comap-mrclam" "--ellipses"
               STDERR_EMPTY)
comap_map_test(mrclam_bad_option PROGRAM comap-mrclam EXIT 2 ARGS --dataset . --bogus STDOUT_EMPTY
               STDERR_HAS "comap-mrclam: unknown option '--bogus'" "Try 'comap-mrclam --help'.")
comap_map_test(mrclam_both_to_standard_output PROGRAM comap-mrclam EXIT 2 ARGS --dataset . --svg - --map-csv -
               STDOUT_EMPTY STDERR_HAS "'--svg -' and '--map-csv -' would both go to standard output")
comap_map_test(mrclam_no_dataset PROGRAM comap-mrclam EXIT 2 ARGS --split A STDOUT_EMPTY
               STDERR_HAS "--dataset DIR is required")
comap_map_test(mrclam_bad_split PROGRAM comap-mrclam EXIT 2 ARGS --dataset . --split C STDOUT_EMPTY
               STDERR_HAS "--split must be A, B or both")
comap_map_test(mrclam_missing_folder PROGRAM comap-mrclam EXIT 2
               ARGS --dataset no_such_dataset --svg map.svg --map-csv map.csv STDOUT_EMPTY
               STDERR_HAS "no_such_dataset/Barcodes.dat" NO_FILES map.svg map.csv)
comap_map_test(mrclam_malformed_file PROGRAM comap-mrclam EXIT 2
               ARGS --dataset "${bad_dataset}" --svg map.svg --map-csv map.csv STDOUT_EMPTY
               STDERR_HAS "Robot2_Measurement.dat:6:" NO_FILES map.svg map.csv)
comap_map_test(mrclam_malformed_noise_source PROGRAM comap-mrclam EXIT 2
               ARGS --dataset "${bad_dataset}" --noise-from no_such_dataset STDOUT_EMPTY
               STDERR_HAS "Robot2_Measurement.dat:6:")
comap_map_test(mrclam_track_with_solver PROGRAM comap-mrclam EXIT 2 ARGS --track --dataset . --solver ml STDOUT_EMPTY
               STDERR_HAS "--track takes no --solver")
comap_map_test(mrclam_bias_memory_without_track PROGRAM comap-mrclam EXIT 2 ARGS --dataset . --bias-memory 30 STDOUT_EMPTY
               STDERR_HAS "--online, --commands-as-logged, --lag and --bias-memory go with --track")
comap_map_test(mrclam_commands_as_logged_without_track PROGRAM comap-mrclam EXIT 2 ARGS --dataset . --commands-as-logged
               STDOUT_EMPTY STDERR_HAS "--online, --commands-as-logged, --lag and --bias-memory go with --track")
comap_map_test(mrclam_causal_without_online PROGRAM comap-mrclam EXIT 2 ARGS --track --dataset . --causal 10 STDOUT_EMPTY
               STDERR_HAS "--causal goes with --track --online")
comap_map_test(mrclam_causal_not_positive PROGRAM comap-mrclam EXIT 2 ARGS --track --online --dataset . --causal 0 STDOUT_EMPTY
               STDERR_HAS "--causal must be a number of times from 1 to 10000")
comap_map_test(mrclam_bias_memory_not_positive PROGRAM comap-mrclam EXIT 2 ARGS --track --online --dataset . --bias-memory 0
               STDOUT_EMPTY STDERR_HAS "--bias-memory must be a positive number of seconds, or inf")
# Its runs on the whole of MR.CLAM Dataset 7 are tested in an optimized build: tests/data.

# The NAOqi example needs the SDK; examples/naoqi stops with a clear error when it is missing.
if(COMAP_WITH_NAOQI)
  add_subdirectory(naoqi)
endif()
