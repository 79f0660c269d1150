add_executable(env_bench env_bench.cc)
target_link_libraries(env_bench PRIVATE symx_envs benchmark::benchmark)
target_compile_options(env_bench PRIVATE ${SYMX_WARNINGS})

include(${CMAKE_CURRENT_SOURCE_DIR}/trainer_bench.cmake OPTIONAL)
