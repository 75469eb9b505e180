# The ablation of the map's drift correction (issue 12, item 4): config/controller/default.yaml
# (the EKF) with config/perception/perception_drift_uncorrected.yaml, whose
# map_drift_correction is off (the residual under the stance feet is still measured and
# logged). Keep the rest equal to default.yaml (a test checks it). Used by
# scenarios/*_drift_uncorrected.yaml.
model: models/anymal/anymal.xml   # robot MJCF, relative to --root (the source or install folder)
control_rate_hz: 400              # Hz, one tick per HAL state

hal:
  connect_timeout_s: 30.0         # s wall, waiting for stride-sim / the drives to appear
  state_timeout_s: 1.0            # s wall without a new state: stale -> latch damping, exit 3

stand:
  nominal_keyframe: stand         # keyframe of the model to stand in
  duration_s: 2.5                 # s, stand-up blend from the start pose
  kp: [150.0, 150.0, 150.0]       # N m/rad for HAA, HFE, KFE
  kd: [3.0, 3.0, 3.0]             # N m s/rad
  gravity_compensation: true      # holding torques with all four feet in contact

safety:
  max_tilt_rad: 0.8               # rad, roll or pitch beyond this latches damping
  torque_limit: 80.0              # N m, clamp of tau_ff and bound of tau_ff + kp (q* - q) + kd (qd* - qd) (ANYdrive 80 N m continuous)
  kd_damping: 2.0                 # N m s/rad in the safe state
  haa_limits: [-0.72, 0.72]       # rad, soft limits for q*
  hfe_limits: [-2.6, 2.6]         # rad
  kfe_limits: [-2.9, 2.9]         # rad
  joint_limit_margin: 0.15        # rad beyond a soft limit that latches damping
  joint_velocity_limits: [15.0, 15.0, 15.0]  # rad/s HAA, HFE, KFE: |qd*| clamp, measured |qd| beyond + margin latches: 2x the
                                  # ANYdrive limit 7.5 (anymal_facts.md); swings ask beyond 7.5 (clamped there, static_walk_step_up
  joint_velocity_margin: 0.0      # fails), a knee hitting the step edge spikes to 11.3 for one sample; the drive adds no
                                  # torque past 7.5 (sim/drive_model.h): beyond 15 is a runaway or a fall
  max_kp: 400.0                   # N m/rad, kp clamp: 2.7x the stiffest configured gain (stand.kp 150); 80 N m at 0.2 rad error
  max_kd: 20.0                    # N m s/rad, kd clamp: 6.7x stand.kd 3; 80 N m (the torque limit) at 4 rad/s
  imu_quat_norm_tolerance: 0.01   # | |q| - 1 | of the IMU attitude: a filter output is unit to 1e-6; 1 % is corrupt data
  max_gyro_rate: 6.0              # rad/s per gyro axis: turns the base through max_tilt_rad 0.8 in 0.13 s (a tumble
                                  # or a broken sensor); walking stays far below (flying_pace tilts 4.5 deg in all)
  base_collapse_fraction: 0.6     # of the stand's base height above the feet (0.53 m: 0.559 m base, 0.03 m foot
                                  # radius, anymal_facts.md): below 0.32 m; walking sags to 0.87 (height_offset -0.06)
  base_collapse_time_s: 0.2       # s below it that latch: longer than a touch-down dip, shorter than a fall (~0.3 s)

timing:                           # real-time rules of the safety layer (each latches the safe state)
  max_state_gap_s: 0.1            # s of robot time between two states: more = a stall or a lost link
  max_drive_damping_s: 0.05       # s of drive watchdog damping (lost commands) tolerated after the start
  start_grace_ticks: 10           # ticks at the start in which the drives still damp (no command yet)
  tick_overrun_s: 0.0025          # s wall per tick (read to write): longer is a deadline overrun (counted)
  max_consecutive_overruns: 10    # overruns in a row that latch
  max_tick_s: 0.25                # s wall: one tick longer than this latches
  max_plan_age_s: 0.5             # s while walking without a new motion plan: 10 planner cycles (every 20 ticks =
                                  # 50 ms); a half trot stride (0.8 s cycle): the swings in flight aim at stale footholds

recovery:                         # the operator's `recover` after a recoverable latch (README "The safety layer")
  max_tilt_rad: 0.35              # rad roll and pitch: 20 deg, the stand-up's 4-foot holding torques assume level ground
  max_joint_velocity: 0.5         # rad/s every joint: the robot is at rest (damped), not still falling
  feedforward_ramp_s: 0.5         # s, holding torques ramp in from zero (0.04 N m per tick on a 15 N m knee at 400 Hz)

perception:
  config: config/perception/perception_drift_uncorrected.yaml   # map_drift_correction.enabled: false
  process_every_n_frames: 3       # map processing after every 3rd fused depth frame
  map_forward_offset_m: 0.7       # m, the 3 m map window is centred this far ahead of the base
  write_outputs: true             # map_*.png layers and map.csv into the results at the end
  use_map: true                   # plan footholds, swing, torso on the map (false: blind)

locomotion:                       # walking pipeline (when the operator sends commands)
  gait_dir: config/gaits          # gait pattern files <gait_dir>/<name>.yaml
  gaits: [trot, flying_trot, static_walk, pace, flying_pace, dynamic_lateral_walk]
  motion_config: config/motion/motion_optimizer.yaml
  torso_config: config/motion/torso_control.yaml
  foothold_config: config/foothold/foothold.yaml
  swing_config: config/swing/swing.yaml
  wbc_config: config/wbc/wbc.yaml
  contact_config: config/estimation/contact.yaml   # contact estimator (momentum observer) and touch-down rules
  replan_every_n_ticks: 20        # planner cycle every 20 ticks (50 ms at 400 Hz)
  stand_hold_s: 0.5               # s after the stand-up before the walking controller takes over
  height_offset_m: -0.03          # m, walking CoM height relative to standing (knee margin)
  max_swing_reach_m: 0.58         # m, swing-foot references within this of the HFE joint (knee straight: 0.62)
  unload_time_s: 0.04             # s, WBC force cap of a foot ramps to min_normal_force before lift-off
  load_time_s: 0.04               # s, and back to the robot's weight after touch-down
  max_acceleration: 0.5           # m/s^2, ramp of the commanded velocity
  max_yaw_acceleration: 1.0       # rad/s^2, ramp of the commanded yaw rate
  command_velocity_limits: [0.6, 0.3, 0.6]   # |vx| m/s, |vy| m/s, |yaw rate| rad/s: operator commands beyond are rejected
  swing_kp: [60.0, 60.0, 60.0]    # N m/rad, joint PD of swing legs (HAA, HFE, KFE)
  swing_kd: [2.0, 2.0, 2.0]       # N m s/rad
  stance_kp: [0.0, 0.0, 0.0]      # N m/rad, stance legs: torque feed-forward only
  stance_kd: [0.5, 0.5, 0.5]      # N m s/rad, damping towards the WBC joint velocity

command_socket:                   # operator commands (--command-socket): every line a client sends is carried out
  max_clients: 8                  # connections at once; one more closes the longest idle (a slot for the operator)
  idle_timeout_s: 300.0           # s wall: a client that sent and read nothing this long is closed
  reply_buffer_bytes: 65536       # replies queued for a client that does not read; beyond: dropped (counted)
  max_lines_per_s: 2000.0         # lines per s per client; a faster one is read more slowly (back-pressure)

estimation:
  estimator: ekf                  # ekf (IMU + leg kinematics, the default) | ground_truth (simulator truth, sim only)
  ekf_config: config/estimation/ekf.yaml   # the EKF's noise densities and gates (used with ekf)
