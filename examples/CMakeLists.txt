# The examples build inside comap's tree or, as a consumer would, against an installed comap:
#   cmake -S examples -B build-examples -DCMAKE_PREFIX_PATH=<prefix>
cmake_minimum_required(VERSION 3.25)
project(comap_examples LANGUAGES CXX)

if(PROJECT_IS_TOP_LEVEL)
  option(COMAP_WITH_NAOQI "Build examples/naoqi against the NAOqi SDK (libqi); fails if not found" OFF)
  option(COMAP_EXTERN_TEMPLATES "Compile comap's heavy templates once, in comap_instances (comap_add_instances)" ON)
  find_package(comap CONFIG REQUIRED)
  enable_testing()
  add_library(comap_warnings INTERFACE)
  target_compile_options(comap_warnings INTERFACE -Wall -Wextra -Wpedantic)
  # As a consumer would: comap's heavy templates compiled once, by the function comap installs.
  if(COMAP_EXTERN_TEMPLATES)
    comap_add_instances(comap_instances LAYERS core map io sim)
    set(COMAP_PROGRAM_LIBRARY comap_instances)
  else()
    set(COMAP_PROGRAM_LIBRARY comap::comap)
  endif()
endif()
# The tools' command lines (command_line.hpp); the library itself never needs CLI11.
find_package(CLI11 CONFIG REQUIRED)

add_executable(comap-demo comap_demo.cpp)
target_link_libraries(comap-demo PRIVATE ${COMAP_PROGRAM_LIBRARY} comap_warnings)
add_test(NAME comap_demo_run COMMAND comap-demo WORKING_DIRECTORY "${CMAKE_CURRENT_BINARY_DIR}")

add_executable(comap-usage usage.cpp)
target_link_libraries(comap-usage PRIVATE ${COMAP_PROGRAM_LIBRARY} comap_warnings)
add_test(NAME comap_usage_run COMMAND comap-usage)

add_executable(comap-map comap_map.cpp)
target_link_libraries(comap-map PRIVATE ${COMAP_PROGRAM_LIBRARY} comap_warnings CLI11::CLI11)

# comap_map_test(<name> EXIT <code> ARGS <argument>... [PROGRAM <target, default comap-map>]
#                [STDOUT <file>] [STDOUT_HAS <text>...]
#                [STDERR_HAS <text>...] [FILE <name> [FILE_SAME <file>] [FILE_HAS <text>...]]
#                [NO_FILES <name>...] [STDOUT_EMPTY] [STDERR_EMPTY]): run comap-map on the fixtures in
# data/tests and check what it did (comap_map_test.cmake, through cmake -P).
function(comap_map_test name)
  cmake_parse_arguments(PARSE_ARGV 1 check "STDOUT_EMPTY;STDERR_EMPTY" "EXIT;STDOUT;FILE;FILE_SAME;PROGRAM"
                        "ARGS;STDOUT_HAS;STDERR_HAS;FILE_HAS;NO_FILES")
  if(NOT DEFINED check_PROGRAM)
    set(check_PROGRAM comap-map)
  endif()
  set(definitions "-DPROGRAM=$<TARGET_FILE:${check_PROGRAM}>" "-DDATA=${CMAKE_CURRENT_SOURCE_DIR}/data/tests"
                  "-DWORK=${CMAKE_CURRENT_BINARY_DIR}/comap_map_tests/${name}" "-DEXIT=${check_EXIT}")
  foreach(list ARGS STDOUT_HAS STDERR_HAS FILE_HAS NO_FILES)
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
  add_test(NAME comap_map_${name}
           COMMAND "${CMAKE_COMMAND}" ${definitions} -P "${CMAKE_CURRENT_SOURCE_DIR}/comap_map_test.cmake")
endfunction()

set(two_robots --known known.csv --robot bluenao=blue.csv --robot orangenao=orange.csv)
comap_map_test(two_robots_ml EXIT 0 ARGS ${two_robots} --solver ml STDOUT expected_map.csv STDERR_EMPTY)
comap_map_test(with_std EXIT 0 ARGS ${two_robots} --solver ml --with-std STDOUT expected_map_with_std.csv)
comap_map_test(joint_with_std EXIT 0 ARGS ${two_robots} --joint --with-std STDOUT_HAS "SigmaX" "Robot,orangenao,1.800,0.400,1.570,")
set(three_robots ${two_robots} --robot violetnao=violet.csv)
comap_map_test(joint_localizes_through_mapped_marks EXIT 0 ARGS ${three_robots} --joint
               STDOUT expected_map_with_violet.csv STDERR_EMPTY)
comap_map_test(default_solves_jointly_when_robots_share_a_mark EXIT 0 ARGS ${three_robots}
               STDOUT expected_map_with_violet.csv)
comap_map_test(joint_unreachable_robot EXIT 1
               ARGS --known known.csv --robot bluenao=blue.csv --robot greynao=grey.csv --joint --out map.csv
               FILE map.csv FILE_SAME expected_map_without_grey.csv
               STDERR_HAS "robot 'greynao' (grey.csv) not localized: fewer than 2 known landmarks seen, and the joint solve cannot reach it")
comap_map_test(alone_a_robot_with_one_known_landmark_is_not_localized EXIT 1 ARGS ${three_robots} --solver ml
               STDERR_HAS "violetnao" STDOUT_HAS "Robot,bluenao")
comap_map_test(out_file EXIT 0 ARGS ${two_robots} --out map.csv STDOUT_EMPTY
               FILE map.csv FILE_SAME expected_map.csv NO_FILES map.csv.tmp)
comap_map_test(svg_file EXIT 0 ARGS ${two_robots} --svg map.svg STDOUT expected_map.csv
               FILE map.svg FILE_HAS "<svg" "bluenao" "orangenao" "</svg>" NO_FILES map.svg.tmp)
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
               "Exit status:" "sigma_range" STDERR_EMPTY)

# The study's four experiments as Monte Carlo runs (README: "Reproducing the study").
add_executable(comap-experiments comap_experiments.cpp)
target_link_libraries(comap-experiments PRIVATE ${COMAP_PROGRAM_LIBRARY} comap_warnings CLI11::CLI11)
add_test(NAME comap_experiments_run COMMAND comap-experiments --trials 20)
add_test(NAME comap_experiments_csv
  COMMAND comap-experiments --trials 5 --format csv --scenario "${CMAKE_CURRENT_SOURCE_DIR}/scenarios/study_exp2.csv")
set_tests_properties(comap_experiments_csv PROPERTIES
  PASS_REGULAR_EXPRESSION "^scenario,method,trials,all_m,robot_position_m,robot_heading_rad,unknown_m\nstudy_exp2,pairwise,5,")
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

# The MR.CLAM evaluation. Its run on Dataset 7 needs the shared data and is left out without it.
add_executable(comap-mrclam comap_mrclam.cpp)
target_link_libraries(comap-mrclam PRIVATE ${COMAP_PROGRAM_LIBRARY} comap_warnings CLI11::CLI11)
set(bad_dataset "${CMAKE_CURRENT_SOURCE_DIR}/data/mrclam_malformed")
comap_map_test(mrclam_help PROGRAM comap-mrclam EXIT 0 ARGS --help STDOUT_HAS "Usage: comap-mrclam" STDERR_EMPTY)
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
set(dataset7 "${COMAP_SHARED_DATA_DIR}/mrclam/Dataset7")
if(EXISTS "${dataset7}/Barcodes.dat")
  comap_map_test(mrclam_dataset7_csv PROGRAM comap-mrclam EXIT 0 ARGS --dataset "${dataset7}" --format csv
                 --svg map.svg --map-csv map.csv FILE map.csv FILE_HAS "UnknownLandmark,7,"
                 STDOUT_HAS "dataset,split,solver,snapshots,localized,pos_median_m,pos_p90_m,heading_median_deg,coverage95,map_mapped,map_unknown,map_mean_m,robot1_map_mean_m\nDataset7,A,robust,1093,"
                 STDERR_EMPTY)
  comap_map_test(mrclam_dataset7_noise_from PROGRAM comap-mrclam EXIT 0
                 ARGS --dataset "${dataset7}" --noise-from "${dataset7}" --split B --solver ml --format csv
                 STDOUT_HAS "\nDataset7,B,ml,1093," STDERR_EMPTY)
  comap_map_test(mrclam_dataset7_calibrate PROGRAM comap-mrclam EXIT 0 ARGS --calibrate --dataset "${dataset7}"
                 --svg noise.svg FILE noise.svg FILE_HAS "class=\"fit\"" STDOUT_HAS "range sigma")
endif()

# The NAOqi example needs the SDK; examples/naoqi stops with a clear error when it is missing.
if(COMAP_WITH_NAOQI)
  add_subdirectory(naoqi)
endif()
