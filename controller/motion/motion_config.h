// Configuration of the CoM motion optimizer (thesis Sec 4.2-4.3): model constants, the
// discretisation, every objective weight, slack penalties, the kinematic weighting W
// (eq 4.32) and the solver settings, in one strict config struct.
//
// DoF order everywhere: zeta = (x, y, z, yaw, pitch, roll) in the plane frame P
// [m, m, m, rad, rad, rad]; R_plane_base = Rz(yaw) Ry(pitch) Rx(roll) (eq 4.24).
// Not real-time safe: LoadMotionConfig reads a file and allocates.
#pragma once

#include <Eigen/Core>
#include <array>
#include <string>

namespace stride::motion {

inline constexpr int kNumDofs = 6;
using Vector6d = Eigen::Matrix<double, 6, 1>;

enum class DofSet { kXy, kXyz, kAll };  // optimised DoFs; the others follow the regularizer
int NumActiveDofs(DofSet set);          // 2, 3 or 6 (the first k of zeta)
const char* ToString(DofSet set);
DofSet DofSetFromString(const std::string& s);  // "xy" | "xyz" | "all"; throws invalid_argument

enum class Backend { kSqp, kIpopt };

struct SlackPenalty {
  double lambda_lin = 1.0;     // linear penalty on the slack (eq 4.18 / eq 4.33) [1/unit], >= 0
  double lambda_quad = 100.0;  // quadratic penalty [1/unit^2], > 0

  bool operator==(const SlackPenalty&) const = default;
};

struct SqpSettings {
  int max_iterations = 30;               // SQP iterations, [1, 1000]
  double max_time = 0.5;                 // [s] wall-clock limit, > 0
  double step_tolerance = 1e-4;          // converged when |step|_inf <= tol (and feasible), > 0
  double kkt_tolerance = 1e-3;           // ... or KKT residual |grad L|_inf <= tol (and feasible), > 0
  double constraint_tolerance = 1e-7;    // max violation accepted as feasible [row units], > 0
  double armijo = 1e-4;                  // sufficient-decrease factor of the L1 merit line search, (0, 1)
  double backtrack = 0.5;                // step shrink factor, (0, 1)
  double min_step = 1e-6;                // smallest line-search step before giving up, (0, 1)
  double penalty_factor = 2.0;           // mu >= penalty_factor * |lambda|_inf, >= 1
  bool constraint_hessian = false;       // add sum lambda_i Hess(h_i) to the QP Hessian
  double hessian_regularization = 1e-9;  // added to the diagonal of the QP Hessian, >= 0

  bool operator==(const SqpSettings&) const = default;
};

struct IpoptSettings {
  double tolerance = 1e-8;              // > 0
  double constraint_tolerance = 1e-9;   // > 0
  int max_iterations = 3000;            // [1, 1000000]
  double max_cpu_time = 60.0;           // [s] > 0
  bool limited_memory_hessian = false;  // false: exact (objective + constraint Hessians)
  int print_level = 0;                  // [0, 12]

  bool operator==(const IpoptSettings&) const = default;
};

struct MotionConfig {
  // robot model
  double mass = 52.13;                     // [kg] > 0
  double gravity = 9.81;                   // [m/s^2] > 0
  Eigen::Vector3d inertia{1.2, 3.0, 3.0};  // [kg m^2] diagonal, for L_dot in eq 4.20, > 0
  // [m] CoM -> hip in base frame, LF RF LH RH, finite. The "hip" is the leg's reach centre
  // (model::ReachCentre: the HAA axis level with the HFE joint, HAA + (+-0.0599, 0, 0)), for
  // which the hip-foot distance d gives the knee's HFE-foot distance sqrt(d^2 - 0.026 m^2).
  std::array<Eigen::Vector3d, 4> p_com_hip{Eigen::Vector3d(0.3598, 0.104, 0.0), Eigen::Vector3d(0.3598, -0.104, 0.0),
                                           Eigen::Vector3d(-0.3598, 0.104, 0.0), Eigen::Vector3d(-0.3598, -0.104, 0.0)};
  double d_min = 0.33;  // [m] min hip-to-foot distance (eq 4.22), >= 0 (HFE-foot 0.29)
  double d_max = 0.62;  // [m] max hip-to-foot distance, > d_min (HFE-foot 0.599; knee straight 0.634)

  // discretisation
  // sample counts in [1, 100]
  double max_spline_duration = 0.25;  // [s] longer contact phases are split into splines, > 0
  int objective_samples = 4;          // per spline, for eq 4.10 and eq 4.14
  int path_deviation_samples = 1;     // per spline at t = T i / N (i < N), plus the horizon
                                      // end, for eq 4.17; 1: at the junctions
  int zmp_samples = 3;                // per spline (eq 4.21)
  int kinematic_samples = 3;          // per spline (eq 4.22)

  // what is optimised
  DofSet dofs = DofSet::kAll;
  bool kinematic_constraints = true;
  // W of eq 4.32, entries in [0, 1]: z, pitch, roll only (the thesis's hardware runs, Sec 6.2.2)
  Vector6d kinematic_weights = (Vector6d() << 0, 0, 1, 0, 1, 1).finished();

  // objective weights, per DoF (units: 1/unit^2 of the penalised quantity), >= 0
  Vector6d w_acceleration = Vector6d::Ones();  // eq 4.9
  Vector6d w_previous_pos = Vector6d::Zero();  // eq 4.10 (W0_prev), per second of horizon
  Vector6d w_previous_vel = Vector6d::Zero();  // eq 4.10 (W1_prev)
  Vector6d w_initial_pos = (Vector6d() << 1000, 1000, 1000, 100, 100, 100).finished();  // eq 4.11
  Vector6d w_initial_vel = (Vector6d() << 100, 100, 100, 10, 10, 10).finished();
  Vector6d w_final_pos = Vector6d::Constant(100.0);  // eq 4.13
  Vector6d w_final_vel = Vector6d::Constant(10.0);
  Vector6d w_path_pos = (Vector6d() << 1, 1, 100, 10, 100, 100).finished();      // eq 4.14 (W0_ref), per second
  Vector6d w_path_vel = Vector6d::Zero();                                        // eq 4.14 (W1_ref)
  Vector6d final_box = (Vector6d() << 0.2, 0.2, 0.1, 0.3, 0.2, 0.2).finished();  // eq 4.16 [m, rad], > 0

  // ZMP (eq 4.19-4.21)
  double zmp_margin = 0.02;        // [m] support polygon shrink, [0, 0.2]
  double line_half_width = 0.01;   // [m] two-foot support: strip around the foot line, (0, 0.2]
  double point_half_width = 0.01;  // [m] one-foot support: box around the foot, (0, 0.2]

  // slacks
  bool path_deviation_slacks = true;        // eq 4.17-4.18 for z, pitch, roll (when optimised)
  SlackPenalty path_penalty{1.0, 100.0};    // lambda_lin, lambda_quad of eq 4.18
  int soft_zmp_rows = 0;                    // first ZMP rows softened (h >= -eps), [0, 1000]
  int soft_kinematic_rows = 8;              // n_ineq of eq 4.33, [0, 1000]
  SlackPenalty soft_penalty{100.0, 1.0e4};  // lambda_lin, lambda_quad of eq 4.33 (one slack each)

  Backend backend = Backend::kSqp;
  SqpSettings sqp{};
  IpoptSettings ipopt{};

  bool operator==(const MotionConfig&) const = default;
};

// The defaults equal config/motion/motion_optimizer.yaml (a test compares them).
// Loads a MotionConfig from strict YAML (see config/motion/motion_optimizer.yaml
// for every key with its unit). Unknown or missing keys throw config::ConfigError
// naming file:line and key; invalid values also throw ConfigError.
MotionConfig LoadMotionConfig(const std::string& path);

// Throws std::invalid_argument describing the first invalid field.
void Validate(const MotionConfig& config);

}  // namespace stride::motion
