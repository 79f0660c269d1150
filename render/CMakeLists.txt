# render: `symx render`, headless MuJoCo rendering of episodes (docs/render.md).
# libOSMesa and libEGL are opened at run time; ffmpeg is spawned. None is linked.
add_library(symx_render STATIC
  src/offscreen.cc
  src/gl_context.cc
  src/gl_context_osmesa.cc
  src/gl_context_egl.cc
  src/scene.cc
  src/scene_widowx.cc
  src/scene_reacher.cc
  src/scene_pendulum.cc
  src/scene_point_mass.cc
  src/episode.cc
  src/caption.cc
  src/film_strip.cc
  src/encoder.cc
  src/render_command.cc
  src/landscape.cc
  src/landscape_slice.cc
  src/landscape_command.cc)
target_include_directories(symx_render PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(symx_render PUBLIC symx_runtime symx_envs PRIVATE mujoco::mujoco ${CMAKE_DL_LIBS})
target_compile_options(symx_render PRIVATE ${SYMX_WARNINGS})


# symx landscape draws with <prefix>/share/symx/plot_landscape.py (build and install trees alike)
configure_file(${PROJECT_SOURCE_DIR}/scripts/plot_landscape.py
  ${CMAKE_BINARY_DIR}/share/symx/plot_landscape.py COPYONLY)
install(PROGRAMS ${PROJECT_SOURCE_DIR}/scripts/plot_landscape.py DESTINATION ${CMAKE_INSTALL_DATADIR}/symx)
