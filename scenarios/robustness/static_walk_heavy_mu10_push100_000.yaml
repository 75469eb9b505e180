description: >
  Robustness: static walk forward at 0.1 m/s with the robot 10 % heavier
  (base mass x 1.198: +5.2 kg of 52.1), friction coefficient 1.0 (terrain and feet; nominal 0.8), one control tick
  of command latency, and a 100 N push towards 0 deg (0 = +x, 90 = +y) for 0.2 s at 12 s;
  the controller keeps its nominal model. Criteria as scenarios/trot_push.yaml.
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
    base_mass_scale: 1.198
    friction_scale: 1.25   # friction coefficient 1.0 (0.8 x 1.25)
    command_latency_ticks: 1
commands:
  - {t: 0.0, behavior: stand}
  - {t: 4.0, behavior: walk, gait: static_walk, velocity: [0.1, 0.0, 0.0]}
  - {t: 22.0, behavior: stand}
pushes:
  - {start_s: 12.0, duration_s: 0.2, force: [100.0, 0.0, 0.0]}
criteria:
  settle_time_s: 3.0
  max_tilt_deg: 10.0
  min_base_height: 0.35
  no_body_contact: true
  no_safety_trips: true
  velocity_tracking: {max_rms: 0.1, max_yaw_rms: 0.15, window_s: 1.0, transient_s: 2.5}
  max_stance_slip_m: 0.02
  hip_foot_distance_m: [0.30, 0.62]   # m, HFE to foot centre (knee straight: 0.634)
