# models: the A2C trainer (batched ensemble, LibTorch) and model export.
# a2c.cc is the only file here that includes LibTorch.
add_library(symx_train STATIC src/a2c.cc src/train_command.cc src/sidecar_json.cc)
target_include_directories(symx_train PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(symx_train
  PUBLIC symx_envs symx_common symx_task_config
  PRIVATE ${TORCH_LIBRARIES} fmt::fmt Threads::Threads)
target_compile_options(symx_train PRIVATE ${SYMX_WARNINGS})
