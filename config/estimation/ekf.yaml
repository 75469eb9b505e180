# Kinematic-inertial EKF (Bloesch et al. 2012, RSS: "State Estimation for Legged Robots -
# Consistent Fusion of Leg Kinematics and IMU"); equations in
# controller/estimation/ekf_model.h, behaviour in controller/estimation/kinematic_inertial_ekf.h.
# Every key is required; unknown keys are errors.
#
# Where the numbers come from. ANYmal carries a MEMS IMU of the Xsens MTi-100 / Epson
# M-G36x class. Their datasheets give white noise of the order of 0.01 deg/s/sqrt(Hz)
# (1.7e-4 rad/s/sqrt(Hz)) for the gyro and 60 ug/sqrt(Hz) (6e-4 m/s^2/sqrt(Hz)) for the
# accelerometer, and in-run bias stabilities of the order of 10 deg/h and 15-40 ug. A
# filter on a walking robot sees far more than the sensor floor (foot impacts, vibration,
# IMU-to-base flexibility, the held sample over a 2.5 ms tick), so, as Bloesch et al.
# do, the densities below are the sensor figures inflated (accelerometer x30, gyro x10)
# and the bias random walks are large enough to follow a bias within seconds. stride-sim's
# IMU (ideal, or realistic: scenario `sim: sensors:`) outputs the means of rate and
# specific force over each 2.5 ms period, as an integrating IMU does.
ekf:
  accel_noise_density: 0.02        # [m/s^2/sqrt(Hz)] sigma_f, white accelerometer noise (datasheet ~6e-4, x30)
  gyro_noise_density: 0.002        # [rad/s/sqrt(Hz)] sigma_w, white gyro noise (datasheet ~1.7e-4, x10)
  accel_bias_random_walk: 0.001    # [m/s^3/sqrt(Hz)] sigma_bf
  gyro_bias_random_walk: 0.0001    # [rad/s^2/sqrt(Hz)] sigma_bw
  foot_random_walk: 0.01           # [m/sqrt(s)] sigma_p, a stance foot's creep (Bloesch: the slip tolerance)
  accel_change_noise_gain: 1.0     # [-] impacts: velocity variance += (gain dt |f_k - f_k-1|)^2 per tick (beyond the
                                   # white noise's 4 sqrt(2) accel_noise_density / sqrt(dt), 2.3 m/s^2). The IMU
                                   # sample is held over the tick, so a touch-down spike of one 0.6 ms physics step
                                   # in it counts 4x (or not at all): 0.1 m/s velocity jumps that, at the densities
                                   # above, the filter took for yaw and position (lateral_walk_step: 7 deg, 12 cm)
  encoder_noise_rad: 0.002         # [rad] joint angle: encoder, gear and link deflection under load
  kinematics_noise_m: 0.005        # [m] per axis: leg model error and the rolling 3 cm foot sphere
  init_position_std_m: 0.001       # [m] the estimate's world frame is where it starts
  init_velocity_std_mps: 0.1       # [m/s] starts at rest
  init_roll_pitch_std_rad: 0.02    # [rad] from the IMU's attitude filter
  init_yaw_std_rad: 0.001          # [rad] yaw defines the world frame
  init_accel_bias_std: 0.1         # [m/s^2] about the datasheet's turn-on bias bound
  init_gyro_bias_std: 0.01         # [rad/s] about 0.5 deg/s turn-on bias
  touchdown_foot_std_m: 1.0        # [m] a foot entering stance: position from kinematics, this uncertain
  innovation_gate_chi2: 16.27      # [-] chi-square, 3 dof, p = 0.999: beyond it a foot measurement is rejected
  slip_reanchor_ticks: 10          # [ticks] rejected this often in a row while other feet agree: slipped, re-anchored
  divergence_time_s: 0.25          # [s] no stance foot accepted this long: divergence (counted, kDiverged)
  max_dt_s: 0.1                    # [s] a larger gap between state stamps: velocity covariance reset, no estimate
                                   # (latches). Up to it the held IMU sample is integrated over the gap: the
                                   # safety layer's timing.max_state_gap_s, which latches beyond anyway; a
                                   # real-time run on a loaded machine skips periods (62 ms seen)
  imu_stale_ticks: 40              # [ticks] bit-identical IMU readings in a row (0.1 s at 400 Hz): stale IMU
  rolling_feet: true               # [-] stance foot spheres roll with the shank (centre moves r_f per rad); false: centres fixed
