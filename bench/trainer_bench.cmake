# The A2C trainer's benchmark (models/); included from bench/CMakeLists.txt.
add_executable(train_bench train_bench.cc)
target_link_libraries(train_bench PRIVATE symx_train symx_model benchmark::benchmark)
target_compile_options(train_bench PRIVATE ${SYMX_WARNINGS})
