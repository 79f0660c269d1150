# cli: the `symx` executable. It links runtime/ and the renderer; `symx train`
# runs the trainer of models/ (symx_trainer, with LibTorch) in its place, so
# that neither symx nor runtime/ links LibTorch (runtime/ never includes models/).
add_executable(symx main.cc)
target_link_libraries(symx PRIVATE symx_runtime symx_render CLI11::CLI11)
add_dependencies(symx symx_trainer)
target_compile_definitions(symx PRIVATE SYMX_VERSION="${PROJECT_VERSION}")
target_compile_options(symx PRIVATE ${SYMX_WARNINGS})
install(TARGETS symx RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
