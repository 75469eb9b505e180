description: >
  The robot stands 1 m in front of a 15 cm step and maps it with its front depth camera
  (stereo noise model). Writes the map layers (map_*.png) and map.csv into the results.
seed: 1
duration_s: 4.0
scene:
  type: step
  step: {height: 0.15, distance: 1.45, width: 3.0, length: 2.0}   # edge 1 m ahead of the front feet
initial:
  keyframe: stand
  position: [0.0, 0.0]
depth_camera:
  model: stereo_noise
  width: 424
  height: 240
  rate_hz: 15
criteria:
  base_height: {target: 0.559, tolerance: 0.02}
  settle_time_s: 1.0
  max_tilt_deg: 2.0
