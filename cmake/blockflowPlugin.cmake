# blockflow_add_plugin(<target> SOURCES <file>... [LIBRARIES <lib>...])
#
# Makes <target> a blockflow plugin: a MODULE library (loaded with dlopen, never linked
# against) built against blockflow::engine. One of its sources must contain
# BLOCKFLOW_PLUGIN(name, version, register_fn) from <blockflow/plugin_api.h>.
#
# Symbols are hidden by default (only the entry point is exported), so a plugin's classes
# cannot collide with another plugin's or the CLI's. The output is lib<target>.so in the
# target's build folder.
function(blockflow_add_plugin target)
  cmake_parse_arguments(PARSE_ARGV 1 ARG "" "" "SOURCES;LIBRARIES")
  if(NOT ARG_SOURCES)
    message(FATAL_ERROR "blockflow_add_plugin(${target}): give the plugin's sources: SOURCES a.cpp ...")
  endif()
  if(ARG_UNPARSED_ARGUMENTS)
    message(FATAL_ERROR "blockflow_add_plugin(${target}): unknown arguments ${ARG_UNPARSED_ARGUMENTS}")
  endif()
  add_library(${target} MODULE ${ARG_SOURCES})
  target_link_libraries(${target} PRIVATE blockflow::engine ${ARG_LIBRARIES})
  set_target_properties(${target} PROPERTIES CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON)
endfunction()
