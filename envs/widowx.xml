<!-- WidowX arm for the reach task (rl_reach widowx_reacher-v28), written for MuJoCo 2.2.
     Kinematics from shared/spec/widowx_reach.md (the URDF table); primitive geoms only.
     The arm is moved kinematically (qpos + mj_kinematics); geoms never collide. -->
<mujoco model="widowx_reach">
  <compiler angle="radian" autolimits="true"/>
  <option timestep="0.01" gravity="0 0 0">
    <flag contact="disable"/>
  </option>
  <default>
    <geom contype="0" conaffinity="0" rgba="0.2 0.2 0.25 1"/>
    <joint type="hinge" range="-3.2 3.2" damping="0"/>
  </default>

  <worldbody>
    <light pos="0 0 1.5" dir="0 0 -1"/>
    <geom name="floor" type="plane" size="0.6 0.6 0.01" rgba="0.85 0.85 0.85 1"/>
    <body name="arm_base_link" pos="0 0 0">
      <!-- base cylinder r 0.095 from z 0 to 0.089 -->
      <geom name="base" type="cylinder" size="0.095 0.0445" pos="0 0 0.0445"/>
      <body name="shoulder_link" pos="0 0 0.125">
        <joint name="joint_1" axis="0 0 1"/>
        <geom name="shoulder" type="cylinder" size="0.03 0.018" pos="0 0 -0.018"/>
        <body name="biceps_link" pos="0 0 0">
          <joint name="joint_2" axis="0 1 0"/>
          <geom name="upper_arm" type="capsule" fromto="0 0 0 0.04825 0 0.14203" size="0.0235"/>
          <!-- joint_3 origin rpy (0, pi/2, 0) -->
          <body name="forearm_link" pos="0.04825 0 0.14203" quat="0.7071068 0 0.7071068 0">
            <joint name="joint_3" axis="0 1 0"/>
            <geom name="forearm" type="capsule" fromto="0 0 0 0 0 0.14203" size="0.022"/>
            <body name="wrist_1_link" pos="0 0 0.14203">
              <joint name="joint_4" axis="0 1 0"/>
              <geom name="wrist_1" type="box" size="0.02 0.025 0.03" pos="0 0 0.03"/>
              <body name="wrist_2_link" pos="0 0 0.0715">
                <joint name="joint_5" axis="0 0 1"/>
                <geom name="wrist_2" type="box" size="0.025 0.02 0.015" pos="0 0 0.015"/>
                <!-- joint_6 is fixed: the gripper rail is rigidly attached -->
                <body name="gripper_rail_link" pos="0 0 0.043">
                  <site name="ee" pos="0 0 0" size="0.008" rgba="1 0.5 0 1"/>
                  <geom name="finger_left" type="box" size="0.004 0.012 0.02" pos="0 0.018 0.02"/>
                  <geom name="finger_right" type="box" size="0.004 0.012 0.02" pos="0 -0.018 0.02"/>
                </body>
              </body>
            </body>
          </body>
        </body>
      </body>
    </body>
    <!-- visual-only goal marker, placed through mocap_pos -->
    <body name="goal" mocap="true" pos="0 0 0.3">
      <geom name="goal" type="sphere" size="0.02" rgba="0.1 0.8 0.1 0.6"/>
    </body>
  </worldbody>
</mujoco>
