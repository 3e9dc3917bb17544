# The study's two-robot program on real NAOs. Built only with COMAP_WITH_NAOQI=ON and libqi found
# (NAOqi >= 2.5 C++ SDK: pass -DCMAKE_PREFIX_PATH=<sdk> or use qibuild's toolchain file).
find_package(qi CONFIG QUIET)
if(NOT qi_FOUND)
  find_package(qi QUIET)  # qibuild's Find/Config modules
endif()
if(NOT qi_FOUND)
  message(FATAL_ERROR
    "COMAP_WITH_NAOQI is ON but the NAOqi SDK (libqi) was not found. Point CMAKE_PREFIX_PATH at the "
    "NAOqi C++ SDK (or configure with qibuild's toolchain file), or set COMAP_WITH_NAOQI=OFF.")
endif()

add_executable(comap-naoqi-two-robots two_robots.cpp)
if(TARGET qi::qi)
  target_link_libraries(comap-naoqi-two-robots PRIVATE qi::qi)
else()
  target_include_directories(comap-naoqi-two-robots SYSTEM PRIVATE ${QI_INCLUDE_DIRS})
  target_link_libraries(comap-naoqi-two-robots PRIVATE ${QI_LIBRARIES})
endif()
target_link_libraries(comap-naoqi-two-robots PRIVATE comap::comap comap_warnings)
