description: >
  trot_step_down on what a real ANYmal measures: realistic sensors (scenarios/parser/sensor_options.h)
  instead of the simulator's exact values, under the default estimator (the
  kinematic-inertial EKF); the map is fused on the estimated pose. Otherwise trot_step_down.yaml:
  Stand on a 15 cm platform, trot at 0.3 m/s down its edge (1.5 m ahead) and on 2 m
  past it, stand.
  Terrain scenario of issue 11, item 8 (stereo camera on).
seed: 1
duration_s: 20.0
scene:
  type: step
  step: {height: 0.15, distance: 1.5, width: 4.0, length: 4.0, direction: down}   # platform x = -2.5 to 1.5
sim:
  sensors:
    model: realistic              # the defaults of scenarios/parser/sensor_options.h
initial:
  keyframe: stand
  position: [0.0, 0.0]
  yaw_deg: 0.0
depth_camera:
  model: stereo_noise
  width: 424
  height: 240
  rate_hz: 15
commands:
  - {t: 0.0, behavior: stand}
  - {t: 4.0, behavior: walk, gait: trot, velocity: [0.3, 0.0, 0.0]}
  - {t: 17.0, behavior: stand}
criteria:
  # the estimate against the truth from settle_time_s on (issue 12's goals)
  estimator: {velocity_rms_max: 0.05, roll_pitch_rms_max_deg: 1.0, drift_max_fraction: 0.05}
  settle_time_s: 3.0
  max_tilt_deg: 15.0
  min_base_height: 0.35               # m, world z (a fall ends below)
  no_body_contact: true               # any non-foot geom, shanks included
  no_safety_trips: true
  max_stance_slip_m: 0.02
  hip_foot_distance_m: [0.30, 0.62]   # m, HFE to foot centre (knee straight: 0.634)
  reach: {x_min: 2.6, y_min: -1.0, y_max: 1.0, by_s: 17.0}   # base 1.1 m past the edge
