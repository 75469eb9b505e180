description: >
  Driving the robot by hand: real time (wall-clock paced), flat ground, the robot stands
  up and waits; commands come from the operator over the command socket
  (stride run scenarios/operator.yaml --command-socket /tmp/stride.sock, then
  stride cmd --socket /tmp/stride.sock walk trot 0.3 0 0, ..., stand). Live driving can
  go anywhere, so the criteria only ask that the robot does not fall and the safety
  layer never trips.
seed: 1
duration_s: 600.0
scene:
  type: flat
initial:
  keyframe: stand
  position: [0.0, 0.0]
  yaw_deg: 0.0
sim:
  mode: realtime
commands:
  - {t: 0.0, behavior: stand}
criteria:
  settle_time_s: 3.0
  min_base_height: 0.35    # m: below this the robot fell
  no_body_contact: true    # only the feet touch the ground (no fall, no knee or belly landing)
  no_safety_trips: true
