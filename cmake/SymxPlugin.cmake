# symx_add_plugin(NAME SOURCES src... [LIBRARIES libs...] [OUTPUT_DIRECTORY dir])
#
# Builds a symmetry plugin: a MODULE library named libsymx_<NAME>.so, with
# hidden visibility (only the entry function symx_plugin_entry is exported),
# linked to the plugin SDK. The YAML names it as `library: NAME`. The same
# function serves in-tree plugins and third-party ones built with
# find_package(symx). Sources may be C++ or C (.c: the project must enable C,
# e.g. project(x LANGUAGES C CXX)).
function(symx_add_plugin name)
  cmake_parse_arguments(ARG "" "OUTPUT_DIRECTORY" "SOURCES;LIBRARIES" ${ARGN})
  if(NOT ARG_SOURCES)
    message(FATAL_ERROR "symx_add_plugin(${name}): SOURCES is required")
  endif()
  foreach(src ${ARG_SOURCES})
    if(src MATCHES "\\.c$")
      get_property(languages GLOBAL PROPERTY ENABLED_LANGUAGES)
      if(NOT "C" IN_LIST languages)
        message(FATAL_ERROR "symx_add_plugin(${name}): ${src} is C; enable it with project(... LANGUAGES C CXX)")
      endif()
    endif()
  endforeach()
  set(target symx_plugin_${name})
  add_library(${target} MODULE ${ARG_SOURCES})
  target_link_libraries(${target} PRIVATE symx::plugin_sdk ${ARG_LIBRARIES})
  set_target_properties(${target} PROPERTIES
    PREFIX "lib"
    OUTPUT_NAME "symx_${name}"
    CXX_STANDARD 17
    CXX_VISIBILITY_PRESET hidden
    C_VISIBILITY_PRESET hidden
    VISIBILITY_INLINES_HIDDEN ON)
  if(ARG_OUTPUT_DIRECTORY)
    set_target_properties(${target} PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${ARG_OUTPUT_DIRECTORY})
  elseif(DEFINED SYMX_PLUGIN_OUTPUT_DIRECTORY)
    set_target_properties(${target} PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${SYMX_PLUGIN_OUTPUT_DIRECTORY})
  endif()
  # shipped plugins keep the project's warning level; in other projects
  # SYMX_WARNINGS is simply empty
  target_compile_options(${target} PRIVATE ${SYMX_WARNINGS})
endfunction()
