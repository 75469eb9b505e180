description: >
  Stand, static walk at 0.15 m/s up four stairs (15 cm rise, 30 cm run, first edge 1.5
  m ahead) and on 2 m along the landing, stand.
  Terrain scenario of issue 11, item 8 (stereo camera on).
seed: 1
duration_s: 37.5
scene:
  type: stairs
  # edges at x = 1.5, 1.8, 2.1, 2.4; the landing at 0.6 m from 2.4 to 6.4
  stairs: {count: 4, rise: 0.15, run: 0.30, width: 3.0, distance: 1.5, landing: 4.0}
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
  - {t: 34.5, behavior: stand}
criteria:
  settle_time_s: 3.0
  max_tilt_deg: 15.0
  min_base_height: 0.35               # m, world z (a fall ends below)
  no_body_contact: true               # any non-foot geom, shanks included
  no_safety_trips: true
  max_stance_slip_m: 0.02
  hip_foot_distance_m: [0.30, 0.62]   # m, HFE to foot centre (knee straight: 0.634)
  reach: {x_min: 3.4, y_min: -1.0, y_max: 1.0, by_s: 34.5}   # base 1 m past the last edge
