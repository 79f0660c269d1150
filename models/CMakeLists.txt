# models: the A2C trainer (batched ensemble, LibTorch) and model export.
# Only the A2C files (a2c*.cc, batched_mlp.*, fused_rmsprop.cc, grad_norm.cc) include LibTorch.
add_library(symx_train STATIC
  src/a2c.cc src/a2c_rollout.cc src/a2c_update.cc src/a2c_evaluate.cc src/a2c_export.cc
  src/batched_mlp.cc src/fused_rmsprop.cc src/grad_norm.cc
  src/train_command.cc src/train_ranks.cc src/train_config.cc src/train_sidecar.cc src/train_log.cc src/sidecar_json.cc)
target_include_directories(symx_train PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(symx_train
  PUBLIC symx_envs symx_common symx_task_config
  PRIVATE ${TORCH_LIBRARIES} fmt::fmt Threads::Threads)
target_compile_options(symx_train PRIVATE ${SYMX_WARNINGS})
# each FMA there is explicit, so that each form computes what it says (fused_rmsprop.h)
set_source_files_properties(src/fused_rmsprop.cc src/grad_norm.cc PROPERTIES COMPILE_OPTIONS -ffp-contract=off)

# symx train draws learning_curves.png with <prefix>/share/symx/learning_curves.py
# (which imports plot_results.py, put beside it by runtime/CMakeLists.txt)
configure_file(${PROJECT_SOURCE_DIR}/scripts/learning_curves.py
  ${CMAKE_BINARY_DIR}/share/symx/learning_curves.py COPYONLY)
install(PROGRAMS ${PROJECT_SOURCE_DIR}/scripts/learning_curves.py DESTINATION ${CMAKE_INSTALL_DATADIR}/symx)

# the program `symx train` runs (cli/main.cc execs <bin>/../libexec/symx/symx_trainer):
# LibTorch stays out of the symx executable
add_executable(symx_trainer tools/trainer_main.cc)
target_link_libraries(symx_trainer PRIVATE symx_train symx_model)
target_compile_options(symx_trainer PRIVATE ${SYMX_WARNINGS})
set_target_properties(symx_trainer PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/libexec/symx)
install(TARGETS symx_trainer RUNTIME DESTINATION libexec/symx)
