# envs: the task interface and registry, the MuJoCo WidowX reach environment
# (batched, kinematic), the pendulum (Gymnasium Pendulum-v1 in MuJoCo), the
# reacher (Gymnasium Reacher-v5/v4, torque-driven MuJoCo physics) and the
# point_mass example task.
file(READ ${CMAKE_CURRENT_SOURCE_DIR}/widowx.xml SYMX_WIDOWX_MJCF)
configure_file(src/widowx_mjcf.cc.in ${CMAKE_CURRENT_BINARY_DIR}/widowx_mjcf.cc @ONLY)
file(READ ${CMAKE_CURRENT_SOURCE_DIR}/pendulum.xml SYMX_PENDULUM_MJCF)
configure_file(src/pendulum_mjcf.cc.in ${CMAKE_CURRENT_BINARY_DIR}/pendulum_mjcf.cc @ONLY)
file(READ ${CMAKE_CURRENT_SOURCE_DIR}/reacher.xml SYMX_REACHER_MJCF)
configure_file(src/reacher_mjcf.cc.in ${CMAKE_CURRENT_BINARY_DIR}/reacher_mjcf.cc @ONLY)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS widowx.xml pendulum.xml reacher.xml)

add_library(symx_envs STATIC
  src/widowx_reach.cc
  src/widowx_task.cc
  src/point_mass.cc
  src/pendulum.cc
  src/reacher.cc
  src/mujoco_rk4.cc
  src/widowx_lanes.cc
  src/task_registry.cc
  src/episode_runner.cc
  src/mujoco_handlers.cc
  ${CMAKE_CURRENT_BINARY_DIR}/widowx_mjcf.cc
  ${CMAKE_CURRENT_BINARY_DIR}/pendulum_mjcf.cc
  ${CMAKE_CURRENT_BINARY_DIR}/reacher_mjcf.cc)
# the EE chain and the reacher's RK4 step replay MuJoCo's arithmetic operation
# for operation (src/mujoco_spatial.h, src/mujoco_rk4.cc): no FMA
# (-Wno-psabi: mujoco_rk4.cc's and widowx_lanes.cc's vector-typed helpers are inlined into one
# AVX2 and one baseline entry point; no vector crosses a call between them)
set_source_files_properties(src/widowx_reach.cc PROPERTIES COMPILE_OPTIONS -ffp-contract=off)
set_source_files_properties(src/mujoco_rk4.cc src/widowx_lanes.cc PROPERTIES COMPILE_OPTIONS "-ffp-contract=off;-Wno-psabi")
target_include_directories(symx_envs PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
# PUBLIC: widowx_reach.h hands out mjModel pointers, and the tests call MuJoCo
# through CallMujoco on corrupted copies of the model.
target_link_libraries(symx_envs PUBLIC mujoco::mujoco PRIVATE symx_common_headers)
target_compile_options(symx_envs PRIVATE ${SYMX_WARNINGS})
set_target_properties(symx_envs PROPERTIES POSITION_INDEPENDENT_CODE ON)

add_executable(symx_env_demo src/env_demo.cc)
target_link_libraries(symx_env_demo PRIVATE symx_envs)
target_compile_options(symx_env_demo PRIVATE ${SYMX_WARNINGS})
