description: >
  Stand side-on to a 10 cm step (facing -y, the edge 1.5 m to the left), dynamic
  lateral walk sideways at 0.15 m/s up it and on 2 m past it, stand.
  Terrain scenario of issue 11, item 8 (stereo camera on).
seed: 1
duration_s: 31.5
scene:
  type: step
  step: {height: 0.10, distance: 1.5, width: 4.0, length: 5.0}   # block from x = 1.5 to 6.5
initial:
  keyframe: stand
  position: [0.0, 0.0]
  yaw_deg: -90.0   # heading x = world -y: the robot's left (+vy) is world +x
depth_camera:
  model: stereo_noise
  width: 424
  height: 240
  rate_hz: 15
commands:
  - {t: 0.0, behavior: stand}
  - {t: 4.0, behavior: walk, gait: dynamic_lateral_walk, velocity: [0.0, 0.15, 0.0]}
  - {t: 28.5, behavior: stand}
criteria:
  settle_time_s: 3.0
  max_tilt_deg: 15.0
  min_base_height: 0.35               # m, world z (a fall ends below)
  no_body_contact: true               # any non-foot geom, shanks included
  no_safety_trips: true
  max_stance_slip_m: 0.02
  hip_foot_distance_m: [0.30, 0.62]   # m, HFE to foot centre (knee straight: 0.634)
  # base 1.1 m past the edge; |y| <= 1.5 m: on flat ground this walk drifts ~5 cm/s along the heading
  reach: {x_min: 2.6, y_min: -1.5, y_max: 1.5, by_s: 28.5}
