wbc
# Whole-body controller (thesis ch. 5, Table 5.1). Loaded strictly by
# controller/wbc/wbc_config.h: every key required, unknown keys are errors.
wbc:
  # priority 2
  torque_limit: 80.0          # N m, |tau_j| (ANYdrive continuous, anymal_facts.md)
  min_normal_force: 10.0      # N, every stance foot
  max_normal_force: 1000.0    # N, every stance foot (WbcInput can lower it per foot)
  inscribed_pyramid: false    # true: mu / sqrt(2), the pyramid lies inside the cone
  # priority 4: a_des = a_ff + kp (p_ref - p) + kd (v_ref - v), world axes
  kp_com: [100.0, 100.0, 100.0]               # 1/s^2
  kd_com: [20.0, 20.0, 20.0]                  # 1/s
  kp_base_orientation: [100.0, 100.0, 100.0]  # 1/s^2
  kd_base_orientation: [20.0, 20.0, 20.0]     # 1/s
  kp_swing: [400.0, 400.0, 400.0]             # 1/s^2
  kd_swing: [40.0, 40.0, 40.0]                # 1/s
  weight_com_linear: 1.0      # relative weights inside priority 4
  weight_base_angular: 1.0
  weight_swing: 1.0
  # numerics
  regularization: 1.0e-8             # absolute Hessian regulariser per level
  relative_regularization: 1.0e-10   # times the largest Hessian diagonal
  rank_tolerance: 1.0e-9             # null-space rank threshold (relative QR pivot)
  jdot_time_step: 1.0e-5             # s, central difference for Jdot u
  compensate_joint_damping: true     # include the model's joint damping in h
