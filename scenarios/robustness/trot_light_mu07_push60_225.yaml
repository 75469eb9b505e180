description: >
  Robustness: trot forward at 0.4 m/s with the robot 10 % lighter
  (base mass x 0.802: -5.2 kg of 52.1), friction coefficient 0.7 (terrain and feet; nominal 0.8), one control tick
  of command latency, and a 60 N push towards 225 deg (0 = +x, 90 = +y) for 0.2 s at 12 s;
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
    base_mass_scale: 0.802
    friction_scale: 0.875   # friction coefficient 0.7 (0.8 x 0.875)
    command_latency_ticks: 1
commands:
  - {t: 0.0, behavior: stand}
  - {t: 4.0, behavior: walk, gait: trot, velocity: [0.4, 0.0, 0.0]}
  - {t: 22.0, behavior: stand}
pushes:
  - {start_s: 12.0, duration_s: 0.2, force: [-42.4, -42.4, 0.0]}
criteria:
  settle_time_s: 3.0
  max_tilt_deg: 10.0
  min_base_height: 0.35
  no_body_contact: true
  no_safety_trips: true
  velocity_tracking: {max_rms: 0.1, max_yaw_rms: 0.15, window_s: 1.0, transient_s: 2.5}
  max_stance_slip_m: 0.02
  hip_foot_distance_m: [0.30, 0.62]   # m, HFE to foot centre (knee straight: 0.634)
