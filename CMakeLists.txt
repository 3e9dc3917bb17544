cmake_minimum_required(VERSION 3.25)

file(READ "${CMAKE_CURRENT_SOURCE_DIR}/include/comap/core/version.hpp" comap_version_header)
foreach(part MAJOR MINOR PATCH)
  string(REGEX MATCH "#define COMAP_VERSION_${part} ([0-9]+)" _ "${comap_version_header}")
  set(comap_version_${part} "${CMAKE_MATCH_1}")
endforeach()

project(comap
  VERSION ${comap_version_MAJOR}.${comap_version_MINOR}.${comap_version_PATCH}
  DESCRIPTION "Collaborative localization and mapping of a partially known area from landmark observations"
  LANGUAGES CXX)
include(GNUInstallDirs)

option(COMAP_BUILD_TESTS "Build the doctest suite" ${PROJECT_IS_TOP_LEVEL})
option(COMAP_BUILD_EXAMPLES "Build the example programs" ${PROJECT_IS_TOP_LEVEL})
option(COMAP_BUILD_BENCHMARKS "Build the Google Benchmark programs" OFF)
option(COMAP_BUILD_FUZZERS "Build the libFuzzer targets in fuzz/ (clang)" OFF)
option(COMAP_EXTERN_TEMPLATES
  "Compile comap's heavy float and double templates once, in comap_instances, for the tests, examples and benchmarks"
  OFF)
set(COMAP_TEST_UNITY_BATCH 0 CACHE STRING
  "Compile the test files in unity batches of this many (0: each on its own); CI's dev preset batches them")
option(COMAP_TEST_HEADER_UNITS "Compile each public header on its own as part of the tests" ON)
option(COMAP_BUILD_DATA_TESTS
  "Build the tests that run whole real datasets (tests/data; MR.CLAM from COMAP_SHARED_DATA_DIR): meant for an optimized build"
  OFF)
option(COMAP_WITH_NAOQI "Build examples/naoqi against the NAOqi SDK (libqi); fails if not found" OFF)
option(COMAP_WITH_APRILTAG
  "Test adapters/apriltag.hpp against libapriltag (Debian libapriltag-dev, CMake package apriltag); fails if not found" OFF)
option(COMAP_INSTALL "Generate the install target" ${PROJECT_IS_TOP_LEVEL})
set(COMAP_SHARED_DATA_DIR "${CMAKE_CURRENT_SOURCE_DIR}/../shared/data" CACHE PATH
  "Folder with the shared datasets; tests that need it are skipped when it is absent")

find_package(Eigen3 REQUIRED NO_MODULE)
if(Eigen3_VERSION VERSION_LESS 3.4)
  message(FATAL_ERROR "comap needs Eigen 3.4 or newer, found ${Eigen3_VERSION}")
endif()

add_library(comap INTERFACE)
add_library(comap::comap ALIAS comap)
target_compile_features(comap INTERFACE cxx_std_17)
target_include_directories(comap INTERFACE
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(comap INTERFACE Eigen3::Eigen)

# Warnings for comap's own programs only; never exported to users.
add_library(comap_warnings INTERFACE)
target_compile_options(comap_warnings INTERFACE
  $<$<CXX_COMPILER_ID:GNU,Clang>:-Wall -Wextra -Wpedantic -Wshadow>)

include(cmake/comapInstances.cmake)
if(COMAP_BUILD_TESTS OR COMAP_BUILD_EXAMPLES OR COMAP_BUILD_BENCHMARKS OR COMAP_BUILD_FUZZERS OR COMAP_BUILD_DATA_TESTS)
  enable_testing()
endif()
# What comap's own programs link: the header-only library, or it with its instances compiled once.
if(COMAP_EXTERN_TEMPLATES AND (COMAP_BUILD_TESTS OR COMAP_BUILD_EXAMPLES OR COMAP_BUILD_BENCHMARKS))
  comap_add_instances(comap_instances LAYERS core map io sim)
  target_link_libraries(comap_instances PRIVATE comap_warnings)
  set(COMAP_PROGRAM_LIBRARY comap_instances)
else()
  set(COMAP_PROGRAM_LIBRARY comap::comap)
endif()
if(COMAP_WITH_APRILTAG)
  find_package(apriltag CONFIG REQUIRED)
  if(COMAP_BUILD_EXAMPLES)
    include(cmake/comapImageLibraries.cmake)
  endif()
endif()
if(COMAP_BUILD_TESTS)
  add_subdirectory(tests)
endif()
if(COMAP_BUILD_EXAMPLES)
  add_subdirectory(examples)
elseif(COMAP_WITH_NAOQI)
  message(WARNING "COMAP_WITH_NAOQI is ON but COMAP_BUILD_EXAMPLES is OFF: the NAOqi example is not built")
endif()
if(COMAP_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()
if(COMAP_BUILD_DATA_TESTS)
  add_subdirectory(tests/data)
endif()
if(COMAP_BUILD_FUZZERS)
  add_subdirectory(fuzz)
endif()

if(COMAP_INSTALL)
  include(CMakePackageConfigHelpers)
  set(comap_cmake_dir "${CMAKE_INSTALL_DATADIR}/cmake/comap")
  install(TARGETS comap EXPORT comapTargets)
  install(DIRECTORY include/ DESTINATION "${CMAKE_INSTALL_INCLUDEDIR}")
  install(EXPORT comapTargets NAMESPACE comap:: DESTINATION "${comap_cmake_dir}")
  configure_package_config_file(cmake/comapConfig.cmake.in
    "${CMAKE_CURRENT_BINARY_DIR}/comapConfig.cmake"
    INSTALL_DESTINATION "${comap_cmake_dir}")
  write_basic_package_version_file("${CMAKE_CURRENT_BINARY_DIR}/comapConfigVersion.cmake"
    COMPATIBILITY SameMinorVersion ARCH_INDEPENDENT)
  install(FILES
    "${CMAKE_CURRENT_BINARY_DIR}/comapConfig.cmake"
    "${CMAKE_CURRENT_BINARY_DIR}/comapConfigVersion.cmake"
    cmake/comapInstances.cmake
    DESTINATION "${comap_cmake_dir}")
  install(FILES LICENSE DESTINATION "${CMAKE_INSTALL_DATADIR}/doc/comap")
endif()
