find_package(benchmark REQUIRED)

file(GLOB comap_bench_sources CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/*_bench.cpp")
list(REMOVE_ITEM comap_bench_sources "${CMAKE_CURRENT_SOURCE_DIR}/joint_solver_bench.cpp"
     "${CMAKE_CURRENT_SOURCE_DIR}/trajectory_solver_bench.cpp" "${CMAKE_CURRENT_SOURCE_DIR}/fixed_lag_smoother_bench.cpp")
add_executable(comap_bench ${comap_bench_sources})
target_include_directories(comap_bench PRIVATE "${CMAKE_CURRENT_SOURCE_DIR}")
target_link_libraries(comap_bench PRIVATE ${COMAP_PROGRAM_LIBRARY} comap_warnings benchmark::benchmark_main)
add_test(NAME comap_bench COMMAND comap_bench --benchmark_counters_tabular=true)
# The joint solver's benchmark counts heap bytes by interposing malloc (heap_counter.cpp), so it
# is a program of its own: the other benchmarks time the allocator as it is.
add_executable(comap_joint_bench joint_solver_bench.cpp heap_counter.cpp)
target_link_libraries(comap_joint_bench PRIVATE ${COMAP_PROGRAM_LIBRARY} comap_warnings benchmark::benchmark_main)
add_test(NAME comap_joint_bench COMMAND comap_joint_bench --benchmark_counters_tabular=true)
# The trajectory solver on MR.CLAM Dataset 7 (skipped without the shared data), heap counted too.
add_executable(comap_trajectory_bench trajectory_solver_bench.cpp heap_counter.cpp)
target_link_libraries(comap_trajectory_bench PRIVATE ${COMAP_PROGRAM_LIBRARY} comap_warnings benchmark::benchmark_main)
target_compile_definitions(comap_trajectory_bench PRIVATE COMAP_SHARED_DATA_DIR="${COMAP_SHARED_DATA_DIR}")
add_test(NAME comap_trajectory_bench COMMAND comap_trajectory_bench --benchmark_counters_tabular=true)
# The online fixed-lag smoother replaying Dataset 7 (skipped without the shared data), heap counted.
add_executable(comap_fixed_lag_bench fixed_lag_smoother_bench.cpp heap_counter.cpp)
target_link_libraries(comap_fixed_lag_bench PRIVATE ${COMAP_PROGRAM_LIBRARY} comap_warnings benchmark::benchmark_main)
target_compile_definitions(comap_fixed_lag_bench PRIVATE COMAP_SHARED_DATA_DIR="${COMAP_SHARED_DATA_DIR}")
add_test(NAME comap_fixed_lag_bench COMMAND comap_fixed_lag_bench --benchmark_counters_tabular=true)
# GCC 12 at -O3 reports false array-bounds / stringop-overread warnings inside Eigen::umeyama's
# vectorized 2-D means (the peer benchmarked against), not in comap's code.
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  set_source_files_properties(pose_solver_bench.cpp PROPERTIES COMPILE_OPTIONS "-Wno-array-bounds;-Wno-stringop-overread")
endif()
