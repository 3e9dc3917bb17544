# The examples build inside comap's tree or, as a consumer would, against an installed comap:
#   cmake -S examples -B build-examples -DCMAKE_PREFIX_PATH=<prefix>
cmake_minimum_required(VERSION 3.25)
project(comap_examples LANGUAGES CXX)

if(PROJECT_IS_TOP_LEVEL)
  option(COMAP_WITH_NAOQI "Build examples/naoqi against the NAOqi SDK (libqi); fails if not found" OFF)
  find_package(comap CONFIG REQUIRED)
  enable_testing()
  add_library(comap_warnings INTERFACE)
  target_compile_options(comap_warnings INTERFACE -Wall -Wextra -Wpedantic)
endif()

add_executable(comap-demo comap_demo.cpp)
target_link_libraries(comap-demo PRIVATE comap::comap comap_warnings)
add_test(NAME comap_demo_run COMMAND comap-demo WORKING_DIRECTORY "${CMAKE_CURRENT_BINARY_DIR}")

add_executable(comap-usage usage.cpp)
target_link_libraries(comap-usage PRIVATE comap::comap comap_warnings)
add_test(NAME comap_usage_run COMMAND comap-usage)

# The study's four experiments as Monte Carlo runs (README: "Reproducing the study").
add_executable(comap-experiments comap_experiments.cpp)
target_link_libraries(comap-experiments PRIVATE comap::comap comap_warnings)
add_test(NAME comap_experiments_run COMMAND comap-experiments --trials 20)
add_test(NAME comap_experiments_csv
  COMMAND comap-experiments --trials 5 --format csv --scenario "${CMAKE_CURRENT_SOURCE_DIR}/scenarios/study_exp2.csv")
set_tests_properties(comap_experiments_csv PROPERTIES
  PASS_REGULAR_EXPRESSION "^scenario,method,trials,all_m,robot_position_m,robot_heading_rad,unknown_m\n\"study_exp2\",pairwise,5,")
add_test(NAME comap_experiments_bad_scenario COMMAND comap-experiments --scenario no-such-file.csv)
set_tests_properties(comap_experiments_bad_scenario PROPERTIES WILL_FAIL TRUE)

# The layout planner: a heat map of the predicted position sigma over the area.
add_executable(comap-plan comap_plan.cpp)
target_link_libraries(comap-plan PRIVATE comap::comap comap_warnings)
add_test(NAME comap_plan_run
  COMMAND comap-plan "${CMAKE_CURRENT_SOURCE_DIR}/scenarios/study_exp1.csv" --out plan_exp1.svg --cell 0.1
  WORKING_DIRECTORY "${CMAKE_CURRENT_BINARY_DIR}")
set_tests_properties(comap_plan_run PROPERTIES PASS_REGULAR_EXPRESSION "bluenao +at \\(0.75, 0.60, 1.57\\): 0.0[0-9]+ m")
add_test(NAME comap_plan_no_scenario COMMAND comap-plan --cell 0.1)
set_tests_properties(comap_plan_no_scenario PROPERTIES WILL_FAIL TRUE)

# The NAOqi example needs the SDK; examples/naoqi stops with a clear error when it is missing.
if(COMAP_WITH_NAOQI)
  add_subdirectory(naoqi)
endif()
