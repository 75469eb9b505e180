description: >
  trot_forward on the simulator's ground truth as the base state
  (config/controller/ground_truth.yaml) instead of the default EKF: the ablation with a
  perfect external localisation (as the thesis's LiDAR-corrected runs). Stand up, trot
  forward at 0.4 m/s from 4 s to 22 s, stop and stand.
seed: 1
duration_s: 26.0
scene:
  type: flat
controller_config: config/controller/ground_truth.yaml
initial:
  keyframe: stand
  position: [0.0, 0.0]
  yaw_deg: 0.0
commands:
  - {t: 0.0, behavior: stand}
  - {t: 4.0, behavior: walk, gait: trot, velocity: [0.4, 0.0, 0.0]}
  - {t: 22.0, behavior: stand}
criteria:
  settle_time_s: 3.0
  max_tilt_deg: 10.0
  min_base_height: 0.35
  no_body_contact: true
  no_safety_trips: true
  velocity_tracking: {max_rms: 0.1, max_yaw_rms: 0.15, window_s: 1.0, transient_s: 2.5}
  max_stance_slip_m: 0.02
  hip_foot_distance_m: [0.30, 0.62]   # m, HFE to foot centre (knee straight: 0.634)
