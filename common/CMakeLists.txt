# common: the helpers every part shares, with no LibTorch, MuJoCo or Boost in
# them: the strict YAML reader and config schemas, atomic files, paths, text,
# CSV, SHA-256, the output lock, signals, the worker pool and its progress line,
# and LibTorch's own BLAS and Sleef kernels, found at run time (docs/common.md).
# runtime/, models/ and render/ link it; it links nothing of ours.
add_library(symx_common STATIC
  src/yaml_reader.cc
  src/atomic_file.cc
  src/stop_signals.cc
  src/text_util.cc
  src/paths.cc
  src/sha256.cc
  src/csv.cc
  src/output_lock.cc
  src/worker_pool.cc
  src/progress_line.cc
  src/share_script.cc
  src/mpi_world.cc
  src/mpi_jobs.cc
  src/native_kernels.cc
  src/sleef_tanh_replica.cc
  src/machine.cc)
target_include_directories(symx_common PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(symx_common PUBLIC yaml-cpp fmt::fmt Threads::Threads ${CMAKE_DL_LIBS})  # fmt: config_schema.h
target_compile_options(symx_common PRIVATE ${SYMX_WARNINGS})
set_target_properties(symx_common PROPERTIES POSITION_INDEPENDENT_CODE ON)
# Sleef's float multiply-then-add steps, replayed, must not become FMAs
set_source_files_properties(src/sleef_tanh_replica.cc PROPERTIES COMPILE_OPTIONS -ffp-contract=off)
# common's headers alone, for parts that link nothing of common/: envs/ (cpu_isa.h is
# header-only) and the generated build info (provenance.h names MachineInfo)
add_library(symx_common_headers INTERFACE)
target_include_directories(symx_common_headers INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)
if(SYMX_WITH_MPI)  # mpi.h stays inside mpi_world.cc
  target_link_libraries(symx_common PRIVATE MPI::MPI_CXX)
  target_compile_definitions(symx_common PRIVATE SYMX_WITH_MPI)
endif()
