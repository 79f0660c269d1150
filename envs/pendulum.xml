<!-- Gymnasium Pendulum-v1 as a MuJoCo 2.2 model (shared/spec/pendulum.md): a uniform rod,
     m = 1, l = 1, on a horizontal hinge, upright at qpos 0. Mass 1 at l/2 with inertia
     m l^2 / 12 about the COM gives m l^2 / 3 about the pivot; gravity torque m g (l/2) sin(q).
     Euler is semi-implicit (qvel first, then qpos with the new qvel), so with no damping
     qacc = 15 sin(q) + 3 u, Gymnasium's formula. The task clips qvel to +-8 (pendulum.cc). -->
<mujoco model="pendulum">
  <compiler angle="radian" autolimits="true" inertiafromgeom="false"/>
  <option timestep="0.05" gravity="0 0 -10" integrator="Euler">
    <flag contact="disable"/>
  </option>
  <worldbody>
    <body name="rod" pos="0 0 0">
      <joint name="hinge" type="hinge" axis="0 1 0" pos="0 0 0" damping="0" armature="0"/>
      <inertial pos="0 0 0.5" mass="1" diaginertia="0.083333333333333329 0.083333333333333329 1e-9"/>
      <geom name="rod" type="capsule" fromto="0 0 0 0 0 1" size="0.04" contype="0" conaffinity="0"/>
    </body>
  </worldbody>
  <actuator>
    <motor name="torque" joint="hinge" gear="1" ctrlrange="-2 2"/>
  </actuator>
</mujoco>
