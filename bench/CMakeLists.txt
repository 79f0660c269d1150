add_executable(env_bench env_bench.cc)
target_link_libraries(env_bench PRIVATE symx_envs benchmark::benchmark)
target_compile_options(env_bench PRIVATE ${SYMX_WARNINGS})

# the reacher's MuJoCo physics steps per second against a raw mj_step loop
add_executable(reacher_bench reacher_bench.cc)
target_link_libraries(reacher_bench PRIVATE symx_envs benchmark::benchmark)
target_compile_options(reacher_bench PRIVATE ${SYMX_WARNINGS})

include(${CMAKE_CURRENT_SOURCE_DIR}/trainer_bench.cmake OPTIONAL)

# needs the test models library (tests/support)
if(TARGET symx_test_models)
add_executable(runtime_bench runtime_bench.cc)
target_link_libraries(runtime_bench PRIVATE symx_runtime symx_test_models benchmark::benchmark)
target_include_directories(runtime_bench PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)
target_compile_definitions(runtime_bench PRIVATE SYMX_PLUGIN_BUILD_DIR="${SYMX_PLUGIN_OUTPUT_DIRECTORY}"
  SYMX_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_compile_options(runtime_bench PRIVATE ${SYMX_WARNINGS})
add_dependencies(runtime_bench symx_plugin_reflection symx_plugin_rotation)
endif()

# isolate: true against in-process transforms (no LibTorch)
add_executable(isolation_bench isolation_bench.cc)
target_link_libraries(isolation_bench PRIVATE symx_plugins_host benchmark::benchmark)
target_compile_definitions(isolation_bench PRIVATE SYMX_PLUGIN_BUILD_DIR="${SYMX_PLUGIN_OUTPUT_DIRECTORY}")
target_compile_options(isolation_bench PRIVATE ${SYMX_WARNINGS})
add_dependencies(isolation_bench symx_plugin_reflection symx_plugin_server)

# the loading checks' cost per library: child probe vs an already loaded library
add_executable(plugin_probe_bench plugin_probe_bench.cc)
target_link_libraries(plugin_probe_bench PRIVATE symx_plugins_host benchmark::benchmark)
target_compile_definitions(plugin_probe_bench PRIVATE SYMX_PLUGIN_BUILD_DIR="${SYMX_PLUGIN_OUTPUT_DIRECTORY}")
target_compile_options(plugin_probe_bench PRIVATE ${SYMX_WARNINGS})
add_dependencies(plugin_probe_bench symx_plugin_reflection symx_plugin_probe)

# the end-of-run statistics (bootstrap intervals, tests, profile) at Experiment 1's size
add_executable(statistics_bench statistics_bench.cc)
target_link_libraries(statistics_bench PRIVATE symx_statistics benchmark::benchmark)
target_compile_options(statistics_bench PRIVATE ${SYMX_WARNINGS})

# the fixed cost of one job of `symx run` (plugin instances, policy, batch, job file)
if(TARGET symx_test_models)
add_executable(job_cost_bench job_cost_bench.cc)
target_link_libraries(job_cost_bench PRIVATE symx_runtime symx_test_models benchmark::benchmark)
target_include_directories(job_cost_bench PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)
target_compile_definitions(job_cost_bench PRIVATE SYMX_PLUGIN_BUILD_DIR="${SYMX_PLUGIN_OUTPUT_DIRECTORY}"
  SYMX_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_compile_options(job_cost_bench PRIVATE ${SYMX_WARNINGS})
add_dependencies(job_cost_bench symx_plugin_reflection)
endif()
