# CoM motion optimizer (thesis Sec 4.2-4.3). Every key is required; units in comments.
# DoF order of all 6-vectors: x, y, z [m], yaw, pitch, roll [rad].
model:
  mass: 52.13                 # [kg] ANYmal C total mass
  gravity: 9.81               # [m/s^2]
  inertia: [1.2, 3.0, 3.0]    # [kg m^2] diagonal CoM inertia, for L_dot in eq 4.20
  d_min: 0.33                 # [m] min hip to foot distance, eq 4.22 (HFE-foot 0.29 m)
  d_max: 0.62                 # [m] max hip to foot distance (HFE-foot 0.599 m, knee straight 0.634; the scenarios allow 0.62)
  p_com_hip:                  # [m] CoM -> hip, base frame: the reach centre (HAA axis level with HFE, README), HFE-foot = sqrt(d^2 - 0.026 m^2); the planner measures them (model::ReachCentre)
    LF: [0.3598, 0.104, 0.0]
    RF: [0.3598, -0.104, 0.0]
    LH: [-0.3598, 0.104, 0.0]
    RH: [-0.3598, -0.104, 0.0]
discretization:
  max_spline_duration: 0.25   # [s] contact phases longer than this are split
  objective_samples: 4        # per spline, eq 4.10, eq 4.14
  path_deviation_samples: 1   # per spline (t = T i / N) plus the horizon end, eq 4.17; 1: junctions
  zmp_samples: 3              # per spline, eq 4.21
  kinematic_samples: 3        # per spline, eq 4.22
problem:
  dofs: all                   # xy | xyz | all
  kinematic_constraints: true
  kinematic_weights: [0, 0, 1, 0, 1, 1]   # W of eq 4.32, each in [0, 1]
weights:
  acceleration: [1, 1, 1, 1, 1, 1]              # eq 4.9
  previous_position: [0, 0, 0, 0, 0, 0]         # eq 4.10, per second of horizon
  previous_velocity: [0, 0, 0, 0, 0, 0]
  initial_position: [1000, 1000, 1000, 100, 100, 100]   # eq 4.11
  initial_velocity: [100, 100, 100, 10, 10, 10]
  final_position: [100, 100, 100, 100, 100, 100]        # eq 4.13
  final_velocity: [10, 10, 10, 10, 10, 10]
  path_position: [1, 1, 100, 10, 100, 100]              # eq 4.14, per second of horizon
  path_velocity: [0, 0, 0, 0, 0, 0]
  final_box: [0.2, 0.2, 0.1, 0.3, 0.2, 0.2]             # eq 4.16 [m, rad]
zmp:
  margin: 0.02                # [m] support polygon shrink
  line_half_width: 0.01       # [m] two-foot support: strip half width
  point_half_width: 0.01      # [m] one-foot support: box half width
slacks:
  path_deviation: true        # eq 4.17 for z, pitch, roll when optimised
  path_penalty: {lambda_lin: 1.0, lambda_quad: 100.0}     # eq 4.18
  soft_zmp_rows: 0            # first ZMP rows softened
  soft_kinematic_rows: 8      # n_ineq of eq 4.33
  soft_penalty: {lambda_lin: 100.0, lambda_quad: 10000.0} # eq 4.33
backend: sqp                  # sqp | ipopt
sqp:
  max_iterations: 30
  max_time: 0.5               # [s]
  step_tolerance: 1.0e-4      # |d|_inf relative to 1 + |x|_inf
  kkt_tolerance: 1.0e-3       # |grad L|_inf (objective units per variable unit)
  constraint_tolerance: 1.0e-7
  armijo: 1.0e-4
  backtrack: 0.5
  min_step: 1.0e-6
  penalty_factor: 2.0
  constraint_hessian: false
  hessian_regularization: 1.0e-9
ipopt:
  tolerance: 1.0e-8
  constraint_tolerance: 1.0e-9
  max_iterations: 3000
  max_cpu_time: 60.0          # [s]
  limited_memory_hessian: false
  print_level: 0
