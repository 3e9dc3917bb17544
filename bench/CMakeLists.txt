find_package(benchmark REQUIRED)
# Timings mean something only optimized: a Debug build (the dev preset's, sanitized) compiles the
# benchmarks, to keep them building, and registers no ctest test to run them.
if(CMAKE_BUILD_TYPE MATCHES "^(Release|RelWithDebInfo|MinSizeRel)$")
  set(comap_run_benchmarks ON)
else()
  set(comap_run_benchmarks OFF)
endif()
function(comap_benchmark_test name)
  if(comap_run_benchmarks)
    add_test(NAME ${name} COMMAND ${name} --benchmark_counters_tabular=true)
  endif()
endfunction()

file(GLOB comap_bench_sources CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/*_bench.cpp")
list(REMOVE_ITEM comap_bench_sources "${CMAKE_CURRENT_SOURCE_DIR}/joint_solver_bench.cpp"
     "${CMAKE_CURRENT_SOURCE_DIR}/trajectory_solver_bench.cpp" "${CMAKE_CURRENT_SOURCE_DIR}/fixed_lag_smoother_bench.cpp")
add_executable(comap_bench ${comap_bench_sources})
target_include_directories(comap_bench PRIVATE "${CMAKE_CURRENT_SOURCE_DIR}")
target_link_libraries(comap_bench PRIVATE ${COMAP_PROGRAM_LIBRARY} comap_warnings benchmark::benchmark_main)
comap_benchmark_test(comap_bench)
# The joint solver's benchmark counts heap bytes by interposing malloc (heap_counter.cpp), so it
# is a program of its own: the other benchmarks time the allocator as it is.
add_executable(comap_joint_bench joint_solver_bench.cpp heap_counter.cpp)
target_link_libraries(comap_joint_bench PRIVATE ${COMAP_PROGRAM_LIBRARY} comap_warnings benchmark::benchmark_main)
comap_benchmark_test(comap_joint_bench)
# The trajectory solver on MR.CLAM Dataset 7 (skipped without the shared data), heap counted too.
add_executable(comap_trajectory_bench trajectory_solver_bench.cpp heap_counter.cpp)
target_link_libraries(comap_trajectory_bench PRIVATE ${COMAP_PROGRAM_LIBRARY} comap_warnings benchmark::benchmark_main)
target_compile_definitions(comap_trajectory_bench PRIVATE COMAP_SHARED_DATA_DIR="${COMAP_SHARED_DATA_DIR}")
comap_benchmark_test(comap_trajectory_bench)
# The online fixed-lag smoother replaying Dataset 7 (skipped without the shared data), heap counted.
add_executable(comap_fixed_lag_bench fixed_lag_smoother_bench.cpp heap_counter.cpp)
target_link_libraries(comap_fixed_lag_bench PRIVATE ${COMAP_PROGRAM_LIBRARY} comap_warnings benchmark::benchmark_main)
target_compile_definitions(comap_fixed_lag_bench PRIVATE COMAP_SHARED_DATA_DIR="${COMAP_SHARED_DATA_DIR}")
comap_benchmark_test(comap_fixed_lag_bench)
# GCC 12 at -O3 reports false array-bounds / stringop-overread warnings inside Eigen::umeyama's
# vectorized 2-D means (the peer benchmarked against), not in comap's code.
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  set_source_files_properties(pose_solver_bench.cpp PROPERTIES COMPILE_OPTIONS "-Wno-array-bounds;-Wno-stringop-overread")
endif()
# Never run by a Debug build's tests: the benchmarks' own files are compiled there without the
# sanitizers' instrumentation, only to keep them building (heap_counter.cpp keeps it, and under
# ASan leaves malloc to the sanitizer).
if(NOT comap_run_benchmarks)
  foreach(source IN LISTS comap_bench_sources ITEMS joint_solver_bench.cpp trajectory_solver_bench.cpp fixed_lag_smoother_bench.cpp)
    set_property(SOURCE ${source} APPEND PROPERTY COMPILE_OPTIONS -fno-sanitize=all)
  endforeach()
endif()
