description: >
  Robustness, model mismatch: static walk forward at 0.1 m/s while the simulator runs
  models/anymal/anymal_perturbed.xml (other masses, CoM, leg length, foot radius, joint friction;
  the controller keeps models/anymal/anymal.xml), one control tick of command latency and a
  80 N push towards 60 deg for 0.2 s at 12 s. Criteria as scenarios/trot_push.yaml.
seed: 1
duration_s: 25.0
scene:
  type: flat
initial:
  keyframe: stand
  position: [0.0, 0.0]
  yaw_deg: 0.0
sim:
  perturbations:
    robot_model: models/anymal/anymal_perturbed.xml
    command_latency_ticks: 1
commands:
  - {t: 0.0, behavior: stand}
  - {t: 4.0, behavior: walk, gait: static_walk, velocity: [0.1, 0.0, 0.0]}
  - {t: 22.0, behavior: stand}
pushes:
  - {start_s: 12.0, duration_s: 0.2, force: [40.0, 69.3, 0.0]}
criteria:
  settle_time_s: 3.0
  max_tilt_deg: 10.0
  min_base_height: 0.35
  no_body_contact: true
  no_safety_trips: true
  velocity_tracking: {max_rms: 0.1, max_yaw_rms: 0.15, window_s: 1.0, transient_s: 2.5}
  max_stance_slip_m: 0.02
  hip_foot_distance_m: [0.30, 0.62]   # m, HFE to foot centre (knee straight: 0.634)
