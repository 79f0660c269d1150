include(GoogleTest)

# symx_add_test(NAME SOURCES... LIBS ...): one GoogleTest binary per unit
function(symx_add_test name)
  cmake_parse_arguments(T "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${T_SOURCES})
  target_link_libraries(${name} PRIVATE ${T_LIBS} GTest::gtest_main GTest::gmock)
  target_compile_options(${name} PRIVATE ${SYMX_WARNINGS})
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
endfunction()

symx_add_test(widowx_reach_test SOURCES widowx_reach_test.cc LIBS symx_envs)
symx_add_test(text_util_test SOURCES text_util_test.cc LIBS symx_common)
symx_add_test(machine_test SOURCES machine_test.cc LIBS symx_common)
# numerics: fast against Eigen's own tanh, which only support/eigen_tanh_avx2.cc includes (built for AVX2)
symx_add_test(fast_tanh_test SOURCES fast_tanh_test.cc support/eigen_tanh_avx2.cc LIBS symx_common Eigen3::Eigen)
target_include_directories(fast_tanh_test PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/support)
set_source_files_properties(support/eigen_tanh_avx2.cc PROPERTIES COMPILE_OPTIONS "-mavx2;-mfma")
# native_kernels::Tanh's AVX-512 replica of Sleef against Sleef itself (its header is common/src's)
symx_add_test(sleef_tanh_replica_test SOURCES sleef_tanh_replica_test.cc LIBS symx_common)
target_include_directories(sleef_tanh_replica_test PRIVATE ${PROJECT_SOURCE_DIR}/common/src ${CMAKE_CURRENT_SOURCE_DIR}/support)

# the trainer's tests (models/) are listed in their own file
include(${CMAKE_CURRENT_SOURCE_DIR}/trainer_tests.cmake OPTIONAL)

# real TorchScript files for the runtime's tests and benchmarks
add_library(symx_test_models STATIC support/test_models.cc)
target_include_directories(symx_test_models PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/support)
target_link_libraries(symx_test_models PRIVATE ${TORCH_LIBRARIES})
target_compile_options(symx_test_models PRIVATE ${SYMX_WARNINGS})

# plugins built only for the tests, among them deliberately broken ones;
# one per line, each tests/plugins/<name>.cc
set(SYMX_TEST_PLUGIN_DIR ${CMAKE_CURRENT_BINARY_DIR}/plugins)
set(SYMX_SIMPLE_TEST_PLUGINS
  mirror_x
  faulty
  misnamed
  small_dims
  no_entry
  batch_bugs
  turn_to
  stateful
  mixer
  tilted_reflection
)
foreach(plugin ${SYMX_SIMPLE_TEST_PLUGINS})
  symx_add_plugin(${plugin} SOURCES plugins/${plugin}.cc OUTPUT_DIRECTORY ${SYMX_TEST_PLUGIN_DIR})
endforeach()
symx_add_plugin(wrong_abi SOURCES plugins/bad_descriptor.cc OUTPUT_DIRECTORY ${SYMX_TEST_PLUGIN_DIR})
target_compile_definitions(symx_plugin_wrong_abi PRIVATE SYMX_TEST_BAD_ABI)
symx_add_plugin(wrong_size SOURCES plugins/bad_descriptor.cc OUTPUT_DIRECTORY ${SYMX_TEST_PLUGIN_DIR})
# plugins written in C from plugin_abi.h alone
enable_language(C)
foreach(plugin mirror_c rude)
  symx_add_plugin(${plugin} SOURCES plugins/${plugin}.c OUTPUT_DIRECTORY ${SYMX_TEST_PLUGIN_DIR})
endforeach()
symx_add_plugin(old_alias SOURCES plugins/old_alias.cc OUTPUT_DIRECTORY ${SYMX_TEST_PLUGIN_DIR})
# plugins that die while loading, in a folder of their own (a listing of the
# folder above must not wait for the hanging one)
set(SYMX_TEST_BROKEN_PLUGIN_DIR ${CMAKE_CURRENT_BINARY_DIR}/broken_plugins)
set(SYMX_TEST_BROKEN_PLUGINS)
foreach(fault THROW SEGV ABORT HANG)
  string(TOLOWER "init_${fault}" plugin)
  symx_add_plugin(${plugin} SOURCES plugins/load_fault.cc OUTPUT_DIRECTORY ${SYMX_TEST_BROKEN_PLUGIN_DIR})
  target_compile_definitions(symx_plugin_${plugin} PRIVATE SYMX_TEST_FAULT_${fault} SYMX_TEST_FAULT_NAME="${plugin}")
  list(APPEND SYMX_TEST_BROKEN_PLUGINS symx_plugin_${plugin})
endforeach()
set(SYMX_TEST_PLUGIN_TARGETS symx_plugin_wrong_abi symx_plugin_wrong_size
  symx_plugin_mirror_c symx_plugin_rude symx_plugin_old_alias ${SYMX_TEST_BROKEN_PLUGINS}
  symx_plugin_reflection symx_plugin_rotation symx_plugin_permutation)
foreach(plugin ${SYMX_SIMPLE_TEST_PLUGINS})
  list(APPEND SYMX_TEST_PLUGIN_TARGETS symx_plugin_${plugin})
endforeach()
add_custom_target(symx_test_plugins DEPENDS ${SYMX_TEST_PLUGIN_TARGETS})

# definitions every runtime test may use
set(SYMX_TEST_DEFINITIONS
  SYMX_TEST_PLUGIN_DIR="${SYMX_TEST_PLUGIN_DIR}"
  SYMX_TEST_BROKEN_PLUGIN_DIR="${SYMX_TEST_BROKEN_PLUGIN_DIR}"
  SYMX_PLUGIN_BUILD_DIR="${SYMX_PLUGIN_OUTPUT_DIRECTORY}"
  SYMX_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

set(SYMX_RUNTIME_TEST_LIBS symx_runtime symx_test_models)
foreach(unit plugin_loader reflection rotation permutation policy model native_model run_config verifier results worker_pool)
  symx_add_test(${unit}_test SOURCES ${unit}_test.cc LIBS ${SYMX_RUNTIME_TEST_LIBS})
  target_compile_definitions(${unit}_test PRIVATE ${SYMX_TEST_DEFINITIONS})
  add_dependencies(${unit}_test symx_test_plugins)
endforeach()
target_include_directories(native_model_test PRIVATE ${PROJECT_SOURCE_DIR}/runtime/src)  # trainer_export.h
# the statistics (rliable's estimates, paired tests): plain C++, no runtime
symx_add_test(statistics_test SOURCES statistics_test.cc LIBS symx_statistics)
symx_add_test(progress_line_test SOURCES progress_line_test.cc LIBS symx_common)
# the plugin file checks and the ELF parser, without the runtime
symx_add_test(elf_check_test SOURCES elf_check_test.cc LIBS symx_plugin_checks)
target_compile_definitions(elf_check_test PRIVATE ${SYMX_TEST_DEFINITIONS})
add_dependencies(elf_check_test symx_test_plugins)
target_include_directories(elf_check_test PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/support)
# loading in a child probe, `symx plugins` and the C plugin through the real binary
symx_add_test(plugin_probe_test SOURCES plugin_probe_test.cc LIBS ${SYMX_RUNTIME_TEST_LIBS})
target_compile_definitions(plugin_probe_test PRIVATE ${SYMX_TEST_DEFINITIONS} SYMX_BINARY="$<TARGET_FILE:symx>")
add_dependencies(plugin_probe_test symx_test_plugins symx)
symx_add_test(run_command_test SOURCES run_command_test.cc LIBS ${SYMX_RUNTIME_TEST_LIBS})
target_compile_definitions(run_command_test PRIVATE ${SYMX_TEST_DEFINITIONS} SYMX_BINARY="$<TARGET_FILE:symx>")
add_dependencies(run_command_test symx_test_plugins symx)
symx_add_test(verify_command_test SOURCES verify_command_test.cc LIBS ${SYMX_RUNTIME_TEST_LIBS})
target_compile_definitions(verify_command_test PRIVATE ${SYMX_TEST_DEFINITIONS} SYMX_BINARY="$<TARGET_FILE:symx>")
add_dependencies(verify_command_test symx_test_plugins symx)
# symx discover: the search on the real tasks and plugins, and through the binary
symx_add_test(discover_test SOURCES discover_test.cc LIBS ${SYMX_RUNTIME_TEST_LIBS})
target_compile_definitions(discover_test PRIVATE ${SYMX_TEST_DEFINITIONS} SYMX_BINARY="$<TARGET_FILE:symx>")
target_include_directories(discover_test PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/support)
add_dependencies(discover_test symx_test_plugins symx)
# the task interface and registry, and point_mass end to end through the binary
symx_add_test(task_test SOURCES task_test.cc LIBS symx_envs)
symx_add_test(episode_runner_test SOURCES episode_runner_test.cc LIBS symx_envs)
target_compile_definitions(task_test PRIVATE ${SYMX_TEST_DEFINITIONS} SYMX_BINARY="$<TARGET_FILE:symx>")
target_include_directories(task_test PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/support)
add_dependencies(task_test symx symx_test_plugins)
# choose: q: the model's optional q(obs, act) and the policy that scores views by it
symx_add_test(q_policy_test SOURCES q_policy_test.cc LIBS ${SYMX_RUNTIME_TEST_LIBS})
target_compile_definitions(q_policy_test PRIVATE ${SYMX_TEST_DEFINITIONS} SYMX_BINARY="$<TARGET_FILE:symx>")
target_include_directories(q_policy_test PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/support)
add_dependencies(q_policy_test symx symx_test_plugins)
# RL Zoo's Pendulum models imported and run through the binary, against their published scores
symx_add_test(pendulum_rl_zoo_test SOURCES pendulum_rl_zoo_test.cc)
target_compile_definitions(pendulum_rl_zoo_test PRIVATE ${SYMX_TEST_DEFINITIONS} SYMX_BINARY="$<TARGET_FILE:symx>")
target_include_directories(pendulum_rl_zoo_test PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/support)
add_dependencies(pendulum_rl_zoo_test symx symx_test_plugins)
# the pendulum task against Gymnasium's formula, and verify of its reflection
symx_add_test(pendulum_test SOURCES pendulum_test.cc LIBS symx_envs)
target_compile_definitions(pendulum_test PRIVATE ${SYMX_TEST_DEFINITIONS} SYMX_BINARY="$<TARGET_FILE:symx>")
target_include_directories(pendulum_test PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/support)
add_dependencies(pendulum_test symx symx_test_plugins)
# the reacher task: its dynamics against a direct mj_step, its symmetries over
# whole episodes, and verify of its presets through the binary
symx_add_test(reacher_test SOURCES reacher_test.cc LIBS symx_envs)
target_compile_definitions(reacher_test PRIVATE ${SYMX_TEST_DEFINITIONS} SYMX_BINARY="$<TARGET_FILE:symx>")
target_include_directories(reacher_test PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/support)
add_dependencies(reacher_test symx symx_test_plugins symx_plugin_planar_rotation)
# the reacher's inline RK4 step against MuJoCo's mj_step, bit for bit
symx_add_test(mujoco_rk4_test SOURCES mujoco_rk4_test.cc LIBS symx_envs)
# plugins/planar_rotation through the real loader
symx_add_test(planar_rotation_test SOURCES planar_rotation_test.cc LIBS ${SYMX_RUNTIME_TEST_LIBS} symx_envs)
target_compile_definitions(planar_rotation_test PRIVATE ${SYMX_TEST_DEFINITIONS})
add_dependencies(planar_rotation_test symx_test_plugins symx_plugin_planar_rotation)

symx_add_test(compare_test SOURCES compare_test.cc LIBS ${SYMX_RUNTIME_TEST_LIBS})
target_compile_definitions(compare_test PRIVATE ${SYMX_TEST_DEFINITIONS} SYMX_BINARY="$<TARGET_FILE:symx>")
add_dependencies(compare_test symx_test_plugins symx)
symx_add_test(results_tables_test SOURCES results_tables_test.cc LIBS symx_common)
target_compile_definitions(results_tables_test PRIVATE ${SYMX_TEST_DEFINITIONS} SYMX_BINARY="$<TARGET_FILE:symx>"
  SYMX_VERSION="${PROJECT_VERSION}")
target_include_directories(results_tables_test PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/support)
add_dependencies(results_tables_test symx_test_plugins symx)
# symx train's learning curves (scripts/learning_curves.py) from a small real training run
symx_add_test(learning_curves_test SOURCES learning_curves_test.cc LIBS symx_common)
target_compile_definitions(learning_curves_test PRIVATE SYMX_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  SYMX_BINARY="$<TARGET_FILE:symx>")
target_include_directories(learning_curves_test PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/support)
add_dependencies(learning_curves_test symx)
symx_add_test(cli_test SOURCES cli_test.cc)
target_compile_definitions(cli_test PRIVATE SYMX_BINARY="$<TARGET_FILE:symx>" SYMX_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_include_directories(cli_test PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/support)
add_dependencies(cli_test symx)

# the plugin SDK from outside: install, build examples/wrist_roll with
# find_package(symx), load it through YAML, verify and run it
add_test(NAME sdk_out_of_tree
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/sdk_out_of_tree_test.sh ${CMAKE_BINARY_DIR} ${PROJECT_SOURCE_DIR})
set_tests_properties(sdk_out_of_tree PROPERTIES TIMEOUT 600)

# isolate: true (no LibTorch needed): the crashing plugin and the child-process host
symx_add_plugin(crashing SOURCES plugins/crashing.cc OUTPUT_DIRECTORY ${SYMX_TEST_PLUGIN_DIR})
symx_add_test(isolated_plugin_test SOURCES isolated_plugin_test.cc LIBS symx_plugins_host)
target_include_directories(isolated_plugin_test PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/support)
target_compile_definitions(isolated_plugin_test PRIVATE ${SYMX_TEST_DEFINITIONS})
add_dependencies(isolated_plugin_test symx_plugin_crashing symx_plugin_reflection symx_plugin_rotation
  symx_plugin_server)
add_dependencies(verify_command_test symx_plugin_crashing)
add_dependencies(run_command_test symx_plugin_crashing)

# symx render: MuJoCo offscreen into OSMesa, ffmpeg; real models and plugins
symx_add_test(render_test SOURCES render_test.cc LIBS symx_render symx_test_models)
target_include_directories(render_test PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/support)
target_compile_definitions(render_test PRIVATE ${SYMX_TEST_DEFINITIONS} SYMX_BINARY="$<TARGET_FILE:symx>")
add_dependencies(render_test symx_plugin_reflection symx)
# the same picture checks again on an EGL context (MUJOCO_GL=egl), as RenderTest.*.egl
gtest_discover_tests(render_test TEST_SUFFIX .egl DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600 ENVIRONMENT MUJOCO_GL=egl)
# --gl and MUJOCO_GL through the binary: EGL against OSMesa, EGL's failures, one backend per process
symx_add_test(render_egl_test SOURCES render_egl_test.cc LIBS symx_render symx_test_models)
target_include_directories(render_egl_test PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/support)
target_compile_definitions(render_egl_test PRIVATE ${SYMX_TEST_DEFINITIONS} SYMX_BINARY="$<TARGET_FILE:symx>")
add_dependencies(render_egl_test symx_plugin_reflection symx)
symx_add_test(render_tasks_test SOURCES render_tasks_test.cc LIBS symx_render symx_test_models)
target_include_directories(render_tasks_test PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/support)
target_compile_definitions(render_tasks_test PRIVATE ${SYMX_TEST_DEFINITIONS})
add_dependencies(render_tasks_test symx_plugin_reflection)
# symx landscape: the critic over a grid of goals; the binary runs plot_landscape.py
symx_add_test(landscape_test SOURCES landscape_test.cc LIBS symx_render symx_test_models)
target_include_directories(landscape_test PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/support)
target_compile_definitions(landscape_test PRIVATE ${SYMX_TEST_DEFINITIONS} SYMX_BINARY="$<TARGET_FILE:symx>")
add_dependencies(landscape_test symx_plugin_reflection symx)
# the fault corpus (docs/fault_corpus.md) against the built binary; mounts a
# small tmpfs and a read-only bind mount where permitted (root), else skips those
add_test(NAME fault_corpus
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/fault_corpus_test.sh ${CMAKE_BINARY_DIR} ${PROJECT_SOURCE_DIR})
set_tests_properties(fault_corpus PROPERTIES TIMEOUT 1500)

# symx import sb3 (models/tools/sb3, docs/models.md): real SB3 files (tests/data/sb3)
# imported through the binary, checked against NumPy; hostile and broken files
add_test(NAME Sb3Import.AgainstNumpyAndHostileFiles
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/sb3_import_test.py $<TARGET_FILE:symx>
          ${CMAKE_CURRENT_SOURCE_DIR}/data/sb3)
set_tests_properties(Sb3Import.AgainstNumpyAndHostileFiles PROPERTIES TIMEOUT 900)
# round trip: shipped models written as SB3 2.x A2C zips + vecnormalize.pkl, imported back:
# the same act/value and the same symx run episodes (needs symx and the reflection plugin)
add_test(NAME Sb3RoundTrip
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/sb3_round_trip_test.py $<TARGET_FILE:symx>
          ${CMAKE_SOURCE_DIR})
set_tests_properties(Sb3RoundTrip PROPERTIES TIMEOUT 180)
# the README's speed table is the one scripts/speed_table.py writes (docs/performance.md); a
# README without its generated block is refused
add_test(NAME SpeedTable.ReadmeBlockIsGenerated
  COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/scripts/speed_table.py --check --readme ${PROJECT_SOURCE_DIR}/README.md)
add_test(NAME SpeedTable.AHandWrittenTableIsRefused
  COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/scripts/speed_table.py --check --readme ${PROJECT_SOURCE_DIR}/docs/performance.md)
set_tests_properties(SpeedTable.AHandWrittenTableIsRefused PROPERTIES
  PASS_REGULAR_EXPRESSION "docs/performance.md: expected one speed-table block")
# ... and the imported files through the real loader
symx_add_test(sb3_import_test SOURCES sb3_import_test.cc LIBS symx_model)
target_include_directories(sb3_import_test PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/support)
target_compile_definitions(sb3_import_test PRIVATE SYMX_BINARY="$<TARGET_FILE:symx>"
  SYMX_SB3_DATA="${CMAKE_CURRENT_SOURCE_DIR}/data/sb3")
add_dependencies(sb3_import_test symx)
# the symx Python module (python/, docs/python.md) under Debian's pytest; not
# built in the sanitizer and fuzz builds (an ASan extension cannot load into python3)
if(TARGET symx_python)
  file(MAKE_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/python_tmp)  # each unit's own --basetemp (ctest -j)
  foreach(unit reproduce env errors threads install examples)
    add_test(NAME Python.${unit}
      COMMAND /usr/bin/python3 -m pytest -q -p no:cacheprovider --basetemp=${CMAKE_CURRENT_BINARY_DIR}/python_tmp/${unit}
              ${CMAKE_CURRENT_SOURCE_DIR}/python/test_${unit}.py)
    set_tests_properties(Python.${unit} PROPERTIES TIMEOUT 600
      ENVIRONMENT "PYTHONPATH=${CMAKE_BINARY_DIR}/python;SYMX_BIN=${CMAKE_BINARY_DIR}/bin/symx;SYMX_SOURCE_DIR=${PROJECT_SOURCE_DIR};SYMX_BUILD_DIR=${CMAKE_BINARY_DIR}")
  endforeach()
endif()

# the train messages between ranks, and a world of one without mpirun (any build)
symx_add_test(mpi_messages_test SOURCES mpi_messages_test.cc ${PROJECT_SOURCE_DIR}/models/src/train_ranks.cc
  LIBS symx_common)
target_include_directories(mpi_messages_test PRIVATE ${PROJECT_SOURCE_DIR}/models/src)

# mpirun -n 2 and -n 3 against one process, byte for byte; a rank killed
# mid-run; ranks with other files (docs/scale-out.md). The sanitizer build
# has no MPI by default (OpenMPI is not instrumented): there, mpi_missing.
if(SYMX_WITH_MPI AND NOT SYMX_SANITIZE)
  foreach(mode run train kill errors)
    add_test(NAME mpi_${mode} COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/mpi_test.sh ${CMAKE_BINARY_DIR} ${PROJECT_SOURCE_DIR} ${mode})
    set_tests_properties(mpi_${mode} PROPERTIES TIMEOUT 300 PROCESSORS 2
      ENVIRONMENT "OMPI_ALLOW_RUN_AS_ROOT=1;OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1")
  endforeach()
elseif(NOT SYMX_WITH_MPI)
  # a build without MPI, started as if by mpirun: one line saying how to get MPI
  add_test(NAME mpi_missing COMMAND $<TARGET_FILE:symx> run no_such.yaml)
  set_tests_properties(mpi_missing PROPERTIES ENVIRONMENT "OMPI_COMM_WORLD_SIZE=2"
    PASS_REGULAR_EXPRESSION "^symx run: started by mpirun for 2 ranks, but this symx was built without MPI; install it \\(apt-get install libopenmpi-dev openmpi-bin\\) and rebuild")
endif()

# SYMX_CPU_ISA (symx/common/cpu_isa.h): the paths CPUs without AVX-512 or AVX2
# take, on this one. Whole commands under each cap give the same bytes
# (cpu_isa_test); the kernels' own suites run again under the cap that changes
# their path, as <suite>.avx2 / <Suite.Test>.baseline.
symx_add_test(cpu_isa_test SOURCES cpu_isa_test.cc LIBS symx_common_headers)
target_compile_definitions(cpu_isa_test PRIVATE SYMX_BINARY="$<TARGET_FILE:symx>" SYMX_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_include_directories(cpu_isa_test PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/support)
add_dependencies(cpu_isa_test symx symx_plugin_reflection symx_plugin_rotation symx_plugin_planar_rotation
  symx_plugin_permutation)
# <suite>.avx2: an AVX2 CPU's numbers, symx's AVX2 tanh and RMSprop on OpenBLAS's Haswell
# kernels (a whole binary a test: gtest_discover_tests drops all but the first of two variables)
foreach(suite native_training_test native_model_test a2c_trainer_test fast_tanh_test sleef_tanh_replica_test)
  add_test(NAME ${suite}.avx2 COMMAND ${suite})
  set_tests_properties(${suite}.avx2 PROPERTIES TIMEOUT 900 ENVIRONMENT "SYMX_CPU_ISA=avx2;OPENBLAS_CORETYPE=Haswell")
endforeach()
foreach(suite widowx_reach_test reacher_test)  # the scalar chain; mj_step for the reacher's RK4 lanes
  gtest_discover_tests(${suite} TEST_SUFFIX .baseline DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600 ENVIRONMENT SYMX_CPU_ISA=baseline)
endforeach()

# Experiments 1 and 2 on the 200 shipped models give their recorded digests
# (scripts/check_experiments_unchanged.sh): on OpenBLAS's Haswell kernels,
# which any CPU with AVX2 and FMA runs, so the check is the same on every
# machine; skipped (77) without them. Not under the sanitizers (results, not memory).
if(NOT SYMX_SANITIZE)
  add_test(NAME experiments_unchanged
    COMMAND bash ${PROJECT_SOURCE_DIR}/scripts/check_experiments_unchanged.sh --kernels Haswell ${CMAKE_BINARY_DIR})
  set_tests_properties(experiments_unchanged PROPERTIES TIMEOUT 900 SKIP_RETURN_CODE 77)
  # two shipped reacher models retrained to their bytes (tests/retrain_shipped_test.sh)
  add_test(NAME retrain_shipped
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/retrain_shipped_test.sh ${CMAKE_BINARY_DIR} ${PROJECT_SOURCE_DIR})
  set_tests_properties(retrain_shipped PROPERTIES TIMEOUT 900 SKIP_RETURN_CODE 77)
  # every generated table of README.md and docs/results.md from fresh runs (tests/published_tables_test.sh)
  add_test(NAME published_tables
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/published_tables_test.sh ${CMAKE_BINARY_DIR} ${PROJECT_SOURCE_DIR})
  set_tests_properties(published_tables PROPERTIES TIMEOUT 900 SKIP_RETURN_CODE 77)
endif()
