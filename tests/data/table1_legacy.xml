<!-- The MJCF the string writer produced before the MjSpec builder (issue 10): the
     compiled model of pushrec.mjcf must equal this one field by field. -->
<mujoco model="table1">
  <compiler angle="degree" inertiafromgeom="false" autolimits="true"/>
  <option timestep="0.001" gravity="0 0 -9.81" integrator="implicitfast" cone="elliptic" solver="Newton" iterations="50" impratio="1"/>
  <visual>
    <global offwidth="1280" offheight="960"/>
    <quality shadowsize="0"/>
  </visual>
  <default>
    <default class="left"><geom rgba="0.35 0.55 0.85 1"/></default>
    <default class="right"><geom rgba="0.85 0.45 0.35 1"/></default>
    <default class="torso"><geom rgba="0.75 0.75 0.72 1"/></default>
  </default>
  <asset>
    <texture name="grid" type="2d" builtin="checker" width="256" height="256"
             rgb1="0.82 0.82 0.80" rgb2="0.70 0.70 0.68"/>
    <material name="grid" texture="grid" texrepeat="10 10" reflectance="0"/>
  </asset>
  <worldbody>
    <light name="sun" pos="0 0 4" dir="0 0 -1" directional="true" castshadow="false"/>
    <geom name="floor" type="plane" size="20 20 0.1" material="grid" contype="1" conaffinity="1" condim="3" friction="1 0.005 0.0001"/>
    <body name="torso" pos="0 0 0.911">
      <freejoint name="root"/>
      <inertial pos="0 0 0.383295" mass="16" diaginertia="0.523333 0.456667 0.173333"/>
      <geom name="torso_g0" type="box" size="0.1 0.15 0.275" pos="0 0 0.383295" contype="8" conaffinity="1" friction="1 0.005 0.0001" condim="3" class="torso"/>
      <site name="torso_com" pos="0 0 0.383295" size="0.01"/>
      <geom name="pelvis" type="box" size="0.1 0.12 0.06" pos="0 0 0.06" contype="0" conaffinity="0" mass="0" class="torso"/>
      <geom name="head" type="sphere" size="0.09" pos="0 0 0.758295" contype="0" conaffinity="0" mass="0" class="torso"/>
      <body name="left_hip_yaw_link" pos="0 0.09 0">
        <joint name="left_hip_yaw" axis="0 0 1" range="-40 40" damping="0.2" armature="0.01"/>
        <inertial pos="0 0 0" mass="0.25" diaginertia="0.00016 0.00016 0.00016"/>
        <body name="left_hip_roll_link" pos="0 0 0">
          <joint name="left_hip_roll" axis="1 0 0" range="-35 45" damping="0.2" armature="0.01"/>
          <inertial pos="0 0 0" mass="0.35" diaginertia="0.000224 0.000224 0.000224"/>
          <body name="left_thigh" pos="0 0 0">
            <joint name="left_hip_pitch" axis="0 1 0" range="-110 40" damping="0.2" armature="0.01"/>
            <inertial pos="0 0 -0.176" mass="2.9" diaginertia="0.0485992 0.0485992 0.003625"/>
            <geom name="left_thigh_g0" type="capsule" size="0.05 0.17" pos="0 0 -0.22" contype="2" conaffinity="5" friction="1 0.005 0.0001" condim="3" class="left"/>
            <body name="left_shin" pos="0 0 -0.44">
              <joint name="left_knee" axis="0 1 0" range="0 140" damping="0.2" armature="0.01"/>
              <inertial pos="0 0 -0.1684" mass="1.9" diaginertia="0.0288232 0.0288232 0.00152"/>
              <geom name="left_shin_g0" type="capsule" size="0.04 0.1705" pos="0 0 -0.2105" contype="2" conaffinity="5" friction="1 0.005 0.0001" condim="3" class="left"/>
              <body name="left_ankle_link" pos="0 0 -0.421">
                <joint name="left_ankle_pitch" axis="0 1 0" range="-45 45" damping="0.2" armature="0.01"/>
                <inertial pos="0 0 0" mass="0.12" diaginertia="4.32e-05 4.32e-05 4.32e-05"/>
                <body name="left_foot" pos="0 0 0">
                  <joint name="left_ankle_roll" axis="1 0 0" range="-30 30" damping="0.2" armature="0.01"/>
                  <inertial pos="0 0 -0.035" mass="0.9" diaginertia="0.0008175 0.00315818 0.00384068"/>
                  <geom name="left_foot_g0" type="box" size="0.1015 0.05 0.015" pos="0 0 -0.035" contype="2" conaffinity="5" friction="1 0.005 0.0001" condim="3" class="left"/>
                  <site name="left_sole" pos="0 0 -0.05" size="0.01"/>
                </body>
              </body>
            </body>
          </body>
        </body>
      </body>
      <body name="right_hip_yaw_link" pos="0 -0.09 0">
        <joint name="right_hip_yaw" axis="0 0 1" range="-40 40" damping="0.2" armature="0.01"/>
        <inertial pos="0 0 0" mass="0.25" diaginertia="0.00016 0.00016 0.00016"/>
        <body name="right_hip_roll_link" pos="0 0 0">
          <joint name="right_hip_roll" axis="1 0 0" range="-45 35" damping="0.2" armature="0.01"/>
          <inertial pos="0 0 0" mass="0.35" diaginertia="0.000224 0.000224 0.000224"/>
          <body name="right_thigh" pos="0 0 0">
            <joint name="right_hip_pitch" axis="0 1 0" range="-110 40" damping="0.2" armature="0.01"/>
            <inertial pos="0 0 -0.176" mass="2.9" diaginertia="0.0485992 0.0485992 0.003625"/>
            <geom name="right_thigh_g0" type="capsule" size="0.05 0.17" pos="0 0 -0.22" contype="4" conaffinity="3" friction="1 0.005 0.0001" condim="3" class="right"/>
            <body name="right_shin" pos="0 0 -0.44">
              <joint name="right_knee" axis="0 1 0" range="0 140" damping="0.2" armature="0.01"/>
              <inertial pos="0 0 -0.1684" mass="1.9" diaginertia="0.0288232 0.0288232 0.00152"/>
              <geom name="right_shin_g0" type="capsule" size="0.04 0.1705" pos="0 0 -0.2105" contype="4" conaffinity="3" friction="1 0.005 0.0001" condim="3" class="right"/>
              <body name="right_ankle_link" pos="0 0 -0.421">
                <joint name="right_ankle_pitch" axis="0 1 0" range="-45 45" damping="0.2" armature="0.01"/>
                <inertial pos="0 0 0" mass="0.12" diaginertia="4.32e-05 4.32e-05 4.32e-05"/>
                <body name="right_foot" pos="0 0 0">
                  <joint name="right_ankle_roll" axis="1 0 0" range="-30 30" damping="0.2" armature="0.01"/>
                  <inertial pos="0 0 -0.035" mass="0.9" diaginertia="0.0008175 0.00315818 0.00384068"/>
                  <geom name="right_foot_g0" type="box" size="0.1015 0.05 0.015" pos="0 0 -0.035" contype="4" conaffinity="3" friction="1 0.005 0.0001" condim="3" class="right"/>
                  <site name="right_sole" pos="0 0 -0.05" size="0.01"/>
                </body>
              </body>
            </body>
          </body>
        </body>
      </body>
    </body>
  </worldbody>
  <actuator>
    <motor name="left_hip_yaw" joint="left_hip_yaw" ctrllimited="true" ctrlrange="-60 60" forcelimited="true" forcerange="-60 60"/>
    <motor name="left_hip_roll" joint="left_hip_roll" ctrllimited="true" ctrlrange="-150 150" forcelimited="true" forcerange="-150 150"/>
    <motor name="left_hip_pitch" joint="left_hip_pitch" ctrllimited="true" ctrlrange="-150 150" forcelimited="true" forcerange="-150 150"/>
    <motor name="left_knee" joint="left_knee" ctrllimited="true" ctrlrange="-150 150" forcelimited="true" forcerange="-150 150"/>
    <motor name="left_ankle_pitch" joint="left_ankle_pitch" ctrllimited="true" ctrlrange="-80 80" forcelimited="true" forcerange="-80 80"/>
    <motor name="left_ankle_roll" joint="left_ankle_roll" ctrllimited="true" ctrlrange="-60 60" forcelimited="true" forcerange="-60 60"/>
    <motor name="right_hip_yaw" joint="right_hip_yaw" ctrllimited="true" ctrlrange="-60 60" forcelimited="true" forcerange="-60 60"/>
    <motor name="right_hip_roll" joint="right_hip_roll" ctrllimited="true" ctrlrange="-150 150" forcelimited="true" forcerange="-150 150"/>
    <motor name="right_hip_pitch" joint="right_hip_pitch" ctrllimited="true" ctrlrange="-150 150" forcelimited="true" forcerange="-150 150"/>
    <motor name="right_knee" joint="right_knee" ctrllimited="true" ctrlrange="-150 150" forcelimited="true" forcerange="-150 150"/>
    <motor name="right_ankle_pitch" joint="right_ankle_pitch" ctrllimited="true" ctrlrange="-80 80" forcelimited="true" forcerange="-80 80"/>
    <motor name="right_ankle_roll" joint="right_ankle_roll" ctrllimited="true" ctrlrange="-60 60" forcelimited="true" forcerange="-60 60"/>
  </actuator>
</mujoco>
