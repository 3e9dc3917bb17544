find_package(doctest REQUIRED)
include(doctest)

file(GLOB_RECURSE comap_test_sources CONFIGURE_DEPENDS
  "${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp")

# Each public header compiles on its own: one generated translation unit per header.
file(GLOB_RECURSE comap_public_headers CONFIGURE_DEPENDS
  RELATIVE "${PROJECT_SOURCE_DIR}/include" "${PROJECT_SOURCE_DIR}/include/comap/*.hpp")
set(comap_header_units "")
foreach(header IN LISTS comap_public_headers)
  string(MAKE_C_IDENTIFIER "${header}" unit_name)
  set(unit "${CMAKE_CURRENT_BINARY_DIR}/header_units/${unit_name}.cpp")
  file(CONFIGURE OUTPUT "${unit}" CONTENT "#include <${header}>\n")
  list(APPEND comap_header_units "${unit}")
endforeach()

add_executable(comap_tests main.cpp ${comap_test_sources} ${comap_header_units})
target_include_directories(comap_tests PRIVATE "${CMAKE_CURRENT_SOURCE_DIR}")
target_link_libraries(comap_tests PRIVATE comap::comap comap_warnings doctest::doctest)
target_compile_definitions(comap_tests PRIVATE COMAP_SHARED_DATA_DIR="${COMAP_SHARED_DATA_DIR}")
target_compile_definitions(comap_tests PRIVATE COMAP_EXAMPLES_DIR="${PROJECT_SOURCE_DIR}/examples")
doctest_discover_tests(comap_tests)
