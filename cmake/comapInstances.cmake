# comap_add_instances(<name> [LAYERS <layer>...])
#
# A static library <name> that compiles the float and double instances of comap's heaviest
# templates once (include/comap/core/instantiation.hpp), for the layers named (default: core map;
# also io, sim). Linking it gives a target COMAP_EXTERN_<LAYER>_TEMPLATES for those layers, so that
# its files compile calls to those templates instead of the templates themselves (and the other
# layers' templates, header-only, where they use them). comap itself stays header-only: this is
# an option for programs whose build time matters.
function(comap_add_instances name)
  cmake_parse_arguments(PARSE_ARGV 1 arg "" "" "LAYERS")
  if(NOT arg_LAYERS)
    set(arg_LAYERS core map)
  endif()
  set(sources "")
  set(definitions "")
  foreach(layer IN LISTS arg_LAYERS)
    if(NOT layer MATCHES "^(core|map|io|sim)$")
      message(FATAL_ERROR "comap_add_instances: '${layer}' is not a layer with instances (core, map, io, sim)")
    endif()
    set(source "${CMAKE_CURRENT_BINARY_DIR}/${name}/${layer}_instances.cpp")
    file(CONFIGURE OUTPUT "${source}" CONTENT "#include <comap/${layer}/instantiate.hpp>\n")
    list(APPEND sources "${source}")
    string(TOUPPER "${layer}" upper)
    list(APPEND definitions "COMAP_EXTERN_${upper}_TEMPLATES")
  endforeach()
  add_library(${name} STATIC ${sources})
  target_link_libraries(${name} PUBLIC comap::comap)
  target_compile_definitions(${name} PUBLIC ${definitions})
endfunction()
