description: >
  Stand up from a crouch on flat ground and hold the nominal pose for 10 s.
seed: 1
duration_s: 10.0
scene:
  type: flat
initial:
  keyframe: crouch
  position: [0.0, 0.0]
  yaw_deg: 0.0
criteria:
  base_height: {target: 0.559, tolerance: 0.02}   # m, nominal standing height
  settle_time_s: 3.0
  max_tilt_deg: 2.0
  min_base_height: 0.15
  no_body_contact: true
  no_safety_trips: true
