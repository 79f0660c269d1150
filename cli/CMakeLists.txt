# cli: the `symx` executable. It is the one place that links every part
# (runtime, the trainer of models/, the renderer), so runtime/ never includes models/.
add_executable(symx main.cc)
target_link_libraries(symx PRIVATE symx_runtime symx_train symx_render CLI11::CLI11)
target_compile_definitions(symx PRIVATE SYMX_VERSION="${PROJECT_VERSION}")
target_compile_options(symx PRIVATE ${SYMX_WARNINGS})
install(TARGETS symx RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
