# The shipped symmetry plugins; each is one .cc built with symx_add_plugin.
foreach(plugin reflection rotation permutation planar_rotation)
  symx_add_plugin(${plugin} SOURCES ${plugin}/${plugin}.cc)
  install(TARGETS symx_plugin_${plugin} LIBRARY DESTINATION ${SYMX_PLUGIN_DIR_NAME})
endforeach()
