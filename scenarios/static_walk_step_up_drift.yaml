description: >
  The thesis's map drift (Sec 6.2, ch. 7; issue 12, item 4) reproduced:
  static_walk_step_up_realistic.yaml (realistic sensors, the EKF, the map on the estimated pose)
  on a robot whose hip flexion (HFE) encoders are zeroed 0.75 deg off on every leg
  (sim.sensors.encoders.calibration_offset_rad). The leg kinematics then see each stance
  foot rise by 0.75 deg x the stride under the hip, so the EKF's height drifts up (measured:
  about 2 cm per metre walked, 9 cm over the walk), and the cells under the feet, measured
  up to a metre earlier, lie centimetres below them (uncorrected: 1.1 cm RMS, 2.9 cm at
  most; at 1 deg the robot falls on the step, README "The map's drift").
  With the map's drift correction (config/perception/perception.yaml,
  map_drift_correction) on; static_walk_step_up_drift_uncorrected.yaml is the same run
  without it. metrics.json `map_drift` has the map's error under the stance feet and the
  footholds' height error against the scene.
  Stand, static walk at 0.15 m/s up a 15 cm step (edge 1.5 m ahead) and on 2 m past
  it, stand.
seed: 1
duration_s: 31.5
scene:
  type: step
  step: {height: 0.15, distance: 1.5, width: 4.0, length: 5.0}   # block from x = 1.5 to 6.5
sim:
  sensors:
    model: realistic              # the defaults of scenarios/parser/sensor_options.h
    encoders:
      calibration_offset_rad: [0.0, -0.01309, 0.0]   # HAA, HFE, KFE: HFE 0.75 deg off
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
  - {t: 4.0, behavior: walk, gait: static_walk, velocity: [0.15, 0.0, 0.0]}
  - {t: 28.5, behavior: stand}
criteria:
  settle_time_s: 3.0
  max_tilt_deg: 15.0
  min_base_height: 0.35               # m, world z (a fall ends below)
  no_body_contact: true               # any non-foot geom, shanks included
  no_safety_trips: true
  max_stance_slip_m: 0.02
  hip_foot_distance_m: [0.30, 0.62]   # m, HFE to foot centre (knee straight: 0.634)
  reach: {x_min: 2.6, y_min: -1.0, y_max: 1.0, by_s: 28.5}   # base 1.1 m past the edge
