# runtime: the engine (config, plugin host, models, policy, evaluation,
# results, verify, the subcommands). The shared helpers are in common/.

# bootstrap intervals, paired tests, performance profiles (docs/statistics.md)
add_library(symx_statistics STATIC src/statistics.cc)
target_include_directories(symx_statistics PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_compile_options(symx_statistics PRIVATE ${SYMX_WARNINGS})
set_target_properties(symx_statistics PROPERTIES POSITION_INDEPENDENT_CODE ON)

# The task section of run and training configs (task registry + YAML reader)
add_library(symx_task_config STATIC src/task_config.cc)
target_include_directories(symx_task_config PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(symx_task_config PUBLIC symx_common symx_envs)
target_compile_options(symx_task_config PRIVATE ${SYMX_WARNINGS})
set_target_properties(symx_task_config PROPERTIES POSITION_INDEPENDENT_CODE ON)

# Model loading: the trainer's exports on the native engine, read without
# LibTorch (trainer_export.cc); no LibTorch in this library
add_library(symx_model STATIC src/model.cc src/model_file.cc src/native_mlp.cc src/trainer_export.cc)
target_include_directories(symx_model PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(symx_model PRIVATE symx_common z ${CMAKE_DL_LIBS})
target_compile_options(symx_model PRIVATE ${SYMX_WARNINGS})
# LibTorch's interpreter for every other model: a library of its own, which
# model.cc loads from <bin>/../lib/symx when a model first needs it, so that a
# process whose models all run natively never loads LibTorch
add_library(symx_torchscript MODULE src/torchscript_model.cc src/model_file.cc)
target_include_directories(symx_torchscript PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(symx_torchscript PRIVATE symx_common ${TORCH_LIBRARIES} z)
target_compile_options(symx_torchscript PRIVATE ${SYMX_WARNINGS})
set_target_properties(symx_torchscript PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib/symx
  CXX_VISIBILITY_PRESET hidden)
install(TARGETS symx_torchscript LIBRARY DESTINATION lib/symx)
add_dependencies(symx_model symx_torchscript)  # whatever links symx_model can load it

# the plugin SDK: header-only, the one part of symx for outsiders
add_library(symx_plugin_sdk INTERFACE)
add_library(symx::plugin_sdk ALIAS symx_plugin_sdk)
set_target_properties(symx_plugin_sdk PROPERTIES EXPORT_NAME plugin_sdk)
target_include_directories(symx_plugin_sdk INTERFACE
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(symx_plugin_sdk INTERFACE Boost::headers)
target_compile_features(symx_plugin_sdk INTERFACE cxx_std_17)

# the checks on a plugin before it enters a process (no LibTorch, no Boost):
# file and folders, ELF structure, descriptor; shared by host, probe and fuzzer
add_library(symx_plugin_checks STATIC src/secure_file.cc src/elf_check.cc src/plugin_checks.cc)
target_include_directories(symx_plugin_checks PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_compile_options(symx_plugin_checks PRIVATE ${SYMX_WARNINGS})
set_target_properties(symx_plugin_checks PROPERTIES POSITION_INDEPENDENT_CODE ON)

# loads each plugin in a short-lived child before the host does; the host
# finds it at <exe>/../libexec/symx in the build and install trees
add_executable(symx_plugin_probe tools/plugin_probe.cc)
target_link_libraries(symx_plugin_probe PRIVATE symx_plugin_checks ${CMAKE_DL_LIBS})
target_compile_options(symx_plugin_probe PRIVATE ${SYMX_WARNINGS})
set_target_properties(symx_plugin_probe PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/libexec/symx)
install(TARGETS symx_plugin_probe RUNTIME DESTINATION libexec/symx)

# plugin loading (dlopen of the checked descriptor)
add_library(symx_plugins_host STATIC src/plugin_loader.cc src/plugin_probe_client.cc)
target_include_directories(symx_plugins_host PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(symx_plugins_host PUBLIC symx_common symx_plugin_checks Boost::filesystem ${CMAKE_DL_LIBS})
target_compile_options(symx_plugins_host PRIVATE ${SYMX_WARNINGS})
add_dependencies(symx_plugins_host symx_plugin_probe)  # whatever loads plugins needs the probe

# the engine: config, symmetries, policy, evaluation, results, commands
add_library(symx_runtime STATIC
  src/run_config.cc
  src/symmetry_set.cc
  src/policy.cc
  src/evaluator.cc
  src/results.cc
  src/results_statistics.cc
  src/results_folder.cc
  src/compare_command.cc
  src/figures.cc
  src/provenance.cc
  src/run_plan.cc
  src/run_command.cc
  src/run_ranks.cc
  src/plugins_command.cc
  src/tasks_command.cc
  src/verifier.cc
  src/verify_batch.cc
  src/verify_report.cc
  src/verify_command.cc
  src/verify_setup.cc
  src/symmetry_search.cc
  src/discover_command.cc
  src/import_command.cc)
target_include_directories(symx_runtime PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(symx_runtime PUBLIC symx_common symx_statistics symx_task_config symx_plugins_host symx_model symx_envs Threads::Threads)
target_compile_options(symx_runtime PRIVATE ${SYMX_WARNINGS})

# symx's version and git commit for summary.json's provenance: a generated
# source, written at configure time and checked again at every build (git
# rev-parse and status, about 50 ms); rewritten only when its text changes, so
# an unchanged commit rebuilds nothing. "unknown" outside a git checkout.
set(SYMX_BUILD_INFO ${CMAKE_BINARY_DIR}/generated/symx_build_info.cc)
set(SYMX_BUILD_INFO_COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -DOUTPUT=${SYMX_BUILD_INFO}
  -DVERSION=${PROJECT_VERSION} -P ${PROJECT_SOURCE_DIR}/cmake/SymxBuildInfo.cmake)
execute_process(COMMAND ${SYMX_BUILD_INFO_COMMAND})
add_custom_target(symx_build_info_update COMMAND ${SYMX_BUILD_INFO_COMMAND} BYPRODUCTS ${SYMX_BUILD_INFO} VERBATIM)
add_library(symx_build_info STATIC ${SYMX_BUILD_INFO})
target_include_directories(symx_build_info PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(symx_build_info PRIVATE symx_common_headers)  # provenance.h names MachineInfo
target_compile_options(symx_build_info PRIVATE ${SYMX_WARNINGS})
add_dependencies(symx_build_info symx_build_info_update)
target_link_libraries(symx_runtime PUBLIC symx_build_info)


# the figure script sits at <prefix>/share/symx in the build and install trees
configure_file(${PROJECT_SOURCE_DIR}/scripts/plot_results.py
  ${CMAKE_BINARY_DIR}/share/symx/plot_results.py COPYONLY)
install(PROGRAMS ${PROJECT_SOURCE_DIR}/scripts/plot_results.py DESTINATION ${CMAKE_INSTALL_DATADIR}/symx)
# symx import sb3 runs <prefix>/share/symx/sb3/import_sb3.py (build and install trees alike)
set(SYMX_SB3_IMPORTER import_sb3.py import_errors.py safe_pickle.py torch_scan.py sb3_zip.py vecnormalize.py
  networks.py policies.py)
foreach(file ${SYMX_SB3_IMPORTER})
  configure_file(${PROJECT_SOURCE_DIR}/models/tools/sb3/${file} ${CMAKE_BINARY_DIR}/share/symx/sb3/${file} COPYONLY)
  install(FILES ${PROJECT_SOURCE_DIR}/models/tools/sb3/${file} DESTINATION ${CMAKE_INSTALL_DATADIR}/symx/sb3)
endforeach()

# isolate: true: a plugin instance in a child process (docs/isolation.md). The
# server has no LibTorch; the host finds it at <bin>/../libexec/symx.
add_executable(symx_plugin_server tools/plugin_server.cc)
target_include_directories(symx_plugin_server PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/include ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(symx_plugin_server PRIVATE ${CMAKE_DL_LIBS})
target_compile_options(symx_plugin_server PRIVATE ${SYMX_WARNINGS})
set_target_properties(symx_plugin_server PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/libexec/symx)
install(TARGETS symx_plugin_server RUNTIME DESTINATION ${CMAKE_INSTALL_LIBEXECDIR}/symx)
add_library(symx_isolation STATIC src/isolated_plugin.cc)
target_include_directories(symx_isolation PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(symx_isolation PUBLIC symx_common)
target_compile_options(symx_isolation PRIVATE ${SYMX_WARNINGS})
add_dependencies(symx_isolation symx_plugin_server)
target_link_libraries(symx_plugins_host PUBLIC symx_isolation)
