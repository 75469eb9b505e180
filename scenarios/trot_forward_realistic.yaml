description: >
  trot_forward on what a real ANYmal measures: realistic sensors (IMU noise, biases and
  latency at its mounting pose, quantised noisy encoders, low-passed noisy joint torques)
  instead of the simulator's exact values, under the default estimator (the
  kinematic-inertial EKF). Stand up, trot
  forward at 0.4 m/s from 4 s to 22 s, stop and stand.
seed: 1
duration_s: 26.0
scene:
  type: flat
sim:
  sensors:
    model: realistic              # the defaults of scenarios/parser/sensor_options.h
initial:
  keyframe: stand
  position: [0.0, 0.0]
  yaw_deg: 0.0
commands:
  - {t: 0.0, behavior: stand}
  - {t: 4.0, behavior: walk, gait: trot, velocity: [0.4, 0.0, 0.0]}
  - {t: 22.0, behavior: stand}
criteria:
  settle_time_s: 3.0
  max_tilt_deg: 10.0
  min_base_height: 0.35
  no_body_contact: true
  no_safety_trips: true
  velocity_tracking: {max_rms: 0.1, max_yaw_rms: 0.15, window_s: 1.0, transient_s: 2.5}
  max_stance_slip_m: 0.02
  hip_foot_distance_m: [0.30, 0.62]   # m, HFE to foot centre (knee straight: 0.634)
  # the estimate against the truth from settle_time_s on (issue 12's goals for this trot)
  estimator: {velocity_rms_max: 0.05, roll_pitch_rms_max_deg: 1.0, drift_max_fraction: 0.05}
