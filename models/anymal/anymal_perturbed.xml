<!--
  A perturbed copy of anymal.xml for model-mismatch tests (scenario key
  sim.perturbations.robot_model): stride-sim simulates this robot while stride-controller
  keeps anymal.xml as its model. Same names (base, joints, feet, IMU, cameras, keyframes),
  other numbers:
    base: mass 26.373 -> 28.48 kg (+8 %), inertia +8 %, CoM 1.5 cm further forward and
          5 mm higher
    hips: mass 2.781 -> 3.06 kg (+10 %); thighs: 3.071 -> 2.76 kg (-10 %), their CoM 1 cm
          lower; shanks: 0.58842 -> 0.65 kg (+10 %)
    legs: the foot centre 6 mm lower on the shank (a longer leg), foot radius 0.03 -> 0.032 m
    joints: damping 1.0 -> 1.3 N m s/rad, frictionloss 0.1 -> 0.15 N m
    actuators: position servos (kp 100) under other names, as a third-party file might
          define; stride-sim ignores a file's actuators and applies its drive model
-->
<mujoco model="anymal_c_perturbed">
  <compiler angle="radian" autolimits="true"/>
  <option timestep="0.0005" cone="elliptic" impratio="100" solver="Newton" iterations="50" tolerance="1e-10"/>
  <size njmax="600" nconmax="200"/>

  <default>
    <joint damping="1.3" frictionloss="0.15"/>
    <geom contype="1" conaffinity="0" condim="3" friction="0.8 0.02 0.01" group="1"/>
    <default class="foot">
      <geom type="sphere" size="0.032" condim="3" friction="0.8 0.02 0.01" solimp="0.9 0.95 0.03" solref="0.005 1" rgba="0.1 0.1 0.1 1" priority="1"/>
    </default>
  </default>

  <worldbody>
    <body name="base" pos="0 0 0.6">
      <freejoint name="base"/>
      <inertial pos="-0.00279 -0.00018 0.0135" mass="28.48" fullinertia="0.23405 1.92797 1.98040 0.00996 0.06364 -0.00017"/>
      <geom name="base_box" type="box" size="0.29 0.07 0.09" rgba="0.85 0.45 0.1 1"/>
      <geom name="base_cyl_lf" type="cylinder" pos="0.2175 0.07 0" zaxis="1 0 0" size="0.09 0.0725" rgba="0.85 0.45 0.1 1"/>
      <geom name="base_cyl_rf" type="cylinder" pos="0.2175 -0.07 0" zaxis="1 0 0" size="0.09 0.0725" rgba="0.85 0.45 0.1 1"/>
      <geom name="base_cyl_lh" type="cylinder" pos="-0.2175 0.07 0" zaxis="1 0 0" size="0.09 0.0725" rgba="0.85 0.45 0.1 1"/>
      <geom name="base_cyl_rh" type="cylinder" pos="-0.2175 -0.07 0" zaxis="1 0 0" size="0.09 0.0725" rgba="0.85 0.45 0.1 1"/>
      <geom name="base_face_front" type="box" pos="0.4695 0 0" size="0.055 0.07 0.09" rgba="0.2 0.2 0.2 1"/>
      <geom name="base_face_hind" type="box" pos="-0.4695 0 0" size="0.055 0.07 0.09" rgba="0.2 0.2 0.2 1"/>
      <site name="imu" pos="0.2488 0.00835 0.04628" size="0.01"/>
      <camera name="depth_front" pos="0.48373 0.0175 -0.04195" xyaxes="0 -1 0 0.5 0 0.866025" fovy="58"/>
      <!-- second (right) imager of the front stereo pair: +0.05 m along the optical x axis -->
      <camera name="depth_front_right" pos="0.48373 -0.0325 -0.04195" xyaxes="0 -1 0 0.5 0 0.866025" fovy="58"/>
      <camera name="depth_rear" pos="-0.48373 -0.0175 -0.04195" xyaxes="0 1 0 -0.5 0 0.866025" fovy="58"/>
      <body name="LF_hip" pos="0.2999 0.104 0">
        <inertial pos="0.05666 0.01739 -0.00046" mass="3.06" fullinertia="0.003296 0.004938 0.005833 -4.5e-05 -9.8e-05 0.000136"/>
        <joint name="LF_HAA" axis="1 0 0" range="-0.72 0.49"/>
        <geom name="LF_hip_drive" type="cylinder" pos="0.0599 0.01381 0" zaxis="0 1 0" size="0.05 0.07" rgba="0.75 0.1 0.1 1"/>
        <body name="LF_thigh" pos="0.0599 0.08381 0">
          <inertial pos="-5e-05 0.03081 -0.2557" mass="2.76" fullinertia="0.029904 0.029564 0.004861 -4.4e-05 -9.4e-05 0.004142"/>
          <joint name="LF_HFE" axis="0 1 0"/>
          <geom name="LF_thigh_link" type="box" pos="0 0.03 -0.1413" size="0.0375 0.03 0.1415" rgba="0.2 0.2 0.2 1"/>
          <geom name="LF_knee_drive" type="cylinder" pos="0 0.0303 -0.285" zaxis="0 1 0" size="0.05 0.07" rgba="0.75 0.1 0.1 1"/>
          <body name="LF_shank" pos="0 0.1003 -0.285">
            <inertial pos="0.06125 0.00546 -0.08066" mass="0.65" fullinertia="0.00881 0.010161 0.00155 5.4e-05 0.001819 -2.3e-05"/>
            <joint name="LF_KFE" axis="0 1 0"/>
            <geom name="LF_shank_link" type="box" pos="0.0575 0.02 0" size="0.0575 0.02 0.03375" rgba="0.2 0.2 0.2 1"/>
            <geom name="LF_shank_rod" type="capsule" pos="0.08795 0.01305 -0.169" size="0.0175 0.14125" rgba="0.3 0.3 0.3 1"/>
            <geom name="LF_foot" class="foot" pos="0.08795 0.01305 -0.32147"/>
            <site name="LF_foot" pos="0.08795 0.01305 -0.32147" size="0.01"/>
          </body>
        </body>
      </body>
      <body name="RF_hip" pos="0.2999 -0.104 0">
        <inertial pos="0.05666 -0.01739 -0.00046" mass="3.06" fullinertia="0.003296 0.004938 0.005833 4.5e-05 -9.8e-05 -0.000136"/>
        <joint name="RF_HAA" axis="1 0 0" range="-0.49 0.72"/>
        <geom name="RF_hip_drive" type="cylinder" pos="0.0599 -0.01381 0" zaxis="0 1 0" size="0.05 0.07" rgba="0.75 0.1 0.1 1"/>
        <body name="RF_thigh" pos="0.0599 -0.08381 0">
          <inertial pos="-5e-05 -0.03081 -0.2557" mass="2.76" fullinertia="0.029904 0.029564 0.004861 4.4e-05 -9.4e-05 -0.004142"/>
          <joint name="RF_HFE" axis="0 1 0"/>
          <geom name="RF_thigh_link" type="box" pos="0 -0.03 -0.1413" size="0.0375 0.03 0.1415" rgba="0.2 0.2 0.2 1"/>
          <geom name="RF_knee_drive" type="cylinder" pos="0 -0.0303 -0.285" zaxis="0 1 0" size="0.05 0.07" rgba="0.75 0.1 0.1 1"/>
          <body name="RF_shank" pos="0 -0.1003 -0.285">
            <inertial pos="0.06125 -0.00546 -0.08066" mass="0.65" fullinertia="0.00881 0.010161 0.00155 -5.4e-05 0.001819 2.3e-05"/>
            <joint name="RF_KFE" axis="0 1 0"/>
            <geom name="RF_shank_link" type="box" pos="0.0575 -0.02 0" size="0.0575 0.02 0.03375" rgba="0.2 0.2 0.2 1"/>
            <geom name="RF_shank_rod" type="capsule" pos="0.08795 -0.01305 -0.169" size="0.0175 0.14125" rgba="0.3 0.3 0.3 1"/>
            <geom name="RF_foot" class="foot" pos="0.08795 -0.01305 -0.32147"/>
            <site name="RF_foot" pos="0.08795 -0.01305 -0.32147" size="0.01"/>
          </body>
        </body>
      </body>
      <body name="LH_hip" pos="-0.2999 0.104 0">
        <inertial pos="-0.05666 0.01739 -0.00046" mass="3.06" fullinertia="0.003296 0.004938 0.005833 4.5e-05 9.8e-05 0.000136"/>
        <joint name="LH_HAA" axis="1 0 0" range="-0.72 0.49"/>
        <geom name="LH_hip_drive" type="cylinder" pos="-0.0599 0.01381 0" zaxis="0 1 0" size="0.05 0.07" rgba="0.75 0.1 0.1 1"/>
        <body name="LH_thigh" pos="-0.0599 0.08381 0">
          <inertial pos="5e-05 0.03081 -0.2557" mass="2.76" fullinertia="0.029904 0.029564 0.004861 4.4e-05 9.4e-05 0.004142"/>
          <joint name="LH_HFE" axis="0 1 0"/>
          <geom name="LH_thigh_link" type="box" pos="0 0.03 -0.1413" size="0.0375 0.03 0.1415" rgba="0.2 0.2 0.2 1"/>
          <geom name="LH_knee_drive" type="cylinder" pos="0 0.0303 -0.285" zaxis="0 1 0" size="0.05 0.07" rgba="0.75 0.1 0.1 1"/>
          <body name="LH_shank" pos="0 0.1003 -0.285">
            <inertial pos="-0.06125 0.00546 -0.08066" mass="0.65" fullinertia="0.00881 0.010161 0.00155 -5.4e-05 -0.001819 -2.3e-05"/>
            <joint name="LH_KFE" axis="0 1 0"/>
            <geom name="LH_shank_link" type="box" pos="-0.0575 0.02 0" size="0.0575 0.02 0.03375" rgba="0.2 0.2 0.2 1"/>
            <geom name="LH_shank_rod" type="capsule" pos="-0.08795 0.01305 -0.169" size="0.0175 0.14125" rgba="0.3 0.3 0.3 1"/>
            <geom name="LH_foot" class="foot" pos="-0.08795 0.01305 -0.32147"/>
            <site name="LH_foot" pos="-0.08795 0.01305 -0.32147" size="0.01"/>
          </body>
        </body>
      </body>
      <body name="RH_hip" pos="-0.2999 -0.104 0">
        <inertial pos="-0.05666 -0.01739 -0.00046" mass="3.06" fullinertia="0.003296 0.004938 0.005833 -4.5e-05 9.8e-05 -0.000136"/>
        <joint name="RH_HAA" axis="1 0 0" range="-0.49 0.72"/>
        <geom name="RH_hip_drive" type="cylinder" pos="-0.0599 -0.01381 0" zaxis="0 1 0" size="0.05 0.07" rgba="0.75 0.1 0.1 1"/>
        <body name="RH_thigh" pos="-0.0599 -0.08381 0">
          <inertial pos="5e-05 -0.03081 -0.2557" mass="2.76" fullinertia="0.029904 0.029564 0.004861 -4.4e-05 9.4e-05 -0.004142"/>
          <joint name="RH_HFE" axis="0 1 0"/>
          <geom name="RH_thigh_link" type="box" pos="0 -0.03 -0.1413" size="0.0375 0.03 0.1415" rgba="0.2 0.2 0.2 1"/>
          <geom name="RH_knee_drive" type="cylinder" pos="0 -0.0303 -0.285" zaxis="0 1 0" size="0.05 0.07" rgba="0.75 0.1 0.1 1"/>
          <body name="RH_shank" pos="0 -0.1003 -0.285">
            <inertial pos="-0.06125 -0.00546 -0.08066" mass="0.65" fullinertia="0.00881 0.010161 0.00155 5.4e-05 -0.001819 2.3e-05"/>
            <joint name="RH_KFE" axis="0 1 0"/>
            <geom name="RH_shank_link" type="box" pos="-0.0575 -0.02 0" size="0.0575 0.02 0.03375" rgba="0.2 0.2 0.2 1"/>
            <geom name="RH_shank_rod" type="capsule" pos="-0.08795 -0.01305 -0.169" size="0.0175 0.14125" rgba="0.3 0.3 0.3 1"/>
            <geom name="RH_foot" class="foot" pos="-0.08795 -0.01305 -0.32147"/>
            <site name="RH_foot" pos="-0.08795 -0.01305 -0.32147" size="0.01"/>
          </body>
        </body>
      </body>
    </body>
  </worldbody>

  <actuator>
    <position name="LF_HAA_servo" joint="LF_HAA" kp="100"/> <position name="LF_HFE_servo" joint="LF_HFE" kp="100"/> <position name="LF_KFE_servo" joint="LF_KFE" kp="100"/>
    <position name="RF_HAA_servo" joint="RF_HAA" kp="100"/> <position name="RF_HFE_servo" joint="RF_HFE" kp="100"/> <position name="RF_KFE_servo" joint="RF_KFE" kp="100"/>
    <position name="LH_HAA_servo" joint="LH_HAA" kp="100"/> <position name="LH_HFE_servo" joint="LH_HFE" kp="100"/> <position name="LH_KFE_servo" joint="LH_KFE" kp="100"/>
    <position name="RH_HAA_servo" joint="RH_HAA" kp="100"/> <position name="RH_HFE_servo" joint="RH_HFE" kp="100"/> <position name="RH_KFE_servo" joint="RH_KFE" kp="100"/>
  </actuator>

  <sensor>
    <accelerometer name="imu_acc" site="imu"/>
    <gyro name="imu_gyro" site="imu"/>
    <framequat name="imu_quat" objtype="site" objname="imu"/>
  </sensor>

  <keyframe>
    <!-- anymal.xml's keyframes; with the longer legs the feet are 8 mm lower (stride-sim sets the base height so they touch) -->
    <key name="stand" qpos="0 0 0.559 1 0 0 0  0 0.5236 -0.7854  0 0.5236 -0.7854  0 -0.5236 0.7854  0 -0.5236 0.7854"/>
    <!-- crouched start for stand-up: knees folded, base low; base height puts the feet on flat ground -->
    <key name="crouch" qpos="0 0 0.2577 1 0 0 0  0 1.1 -2.1  0 1.1 -2.1  0 -1.1 2.1  0 -1.1 2.1"/>
  </keyframe>
</mujoco>
