// The CoM motion optimisation NLP of thesis eq 4.7 (Sec 4.2-4.3), transcribed for
// the junction-state parameterisation of quintic_spline.h.
//
// Decision vector x (size num_variables()):
//   [ junction states of optimised DoF 0 | ... | DoF k-1 | slacks ]
//   except when yaw is separable (6 DoFs, and no kinematic constraints or W_yaw = 0
//   without the constraint Hessian): [ x | y | z | pitch | roll | slacks | yaw ], the yaw
//   block being the last separable_variables() entries, its free-fall equalities the last
//   separable_equalities() rows of A_eq, and no inequality row depending on it (in the
//   weighted Jacobian).
//   junction states of one DoF: (pos, vel, acc) at junction times t_0 = 0 < ... < t_n = tau;
//   optimised DoFs are the first k of zeta = (x, y, z, yaw, pitch, roll) (DofSet);
//   the others follow the path regularizer. Slacks: path deviation of z, pitch, roll
//   (eq 4.17, when optimised), one for softened ZMP rows, one for softened kinematic rows
//   (eq 4.33).
// Objective (quadratic, constant Hessian): f(x) = 1/2 x' Q x + c' x + f0, the sum of
//   acceleration (eq 4.9), previous solution (eq 4.10), initial state (eq 4.11), final state
//   (eq 4.12-4.13), path regularizer (eq 4.14) and slack penalties (eq 4.18, eq 4.33). Sampled terms
//   are weighted by the sample spacing, i.e. approximate time integrals.
// Equalities (linear) A_eq x = b_eq: free fall in full-flight phases (ballistic CoM:
//   acceleration (0, 0, -g), zero angular acceleration), eq 4.15 holding by construction.
// Bounds lb <= x <= ub: final box (eq 4.16) on the final positions, slacks >= 0.
// Inequalities h(x) >= 0 (the nonlinear ones are ZMP with z optimised, and kinematic):
//   path deviation (eq 4.17), ZMP (eq 4.21, zmp_constraint.h, softened rows + eps_zmp),
//   kinematic d_min^2 <= h_kin <= d_max^2 (eq 4.22, kinematic_constraint.h; softened rows
//   + eps_kin). The Jacobian has a fixed sparsity pattern (CSR: row_ptr, col_index).
//   Kinematic rows can be returned with the weighted gradient of eq 4.32 (W . grad) —
//   what the SQP and the Ipopt reference use — or the exact one.
// All inputs are in the plane frame P (z along the plane normal).
//
// Lifecycle: Setup() allocates and may throw std::invalid_argument; the evaluation
// functions do not allocate when their outputs have the right sizes. Setup() and its
// steps are in motion_problem_setup.cc, the evaluation in motion_problem.cc.
#pragma once

#include <Eigen/Core>
#include <array>
#include <optional>
#include <vector>

#include "gait/gait_pattern.h"
#include "motion/motion_config.h"
#include "motion/quintic_spline.h"
#include "motion/zmp_constraint.h"

namespace stride::motion {

// Path regularizer pi (eq 4.14): knots in time, pose and velocity linearly interpolated,
// held constant outside the knot range.
struct PathKnot {
  double t = 0.0;                        // [s] from the start of the horizon
  Vector6d pose = Vector6d::Zero();      // zeta [m, rad]
  Vector6d velocity = Vector6d::Zero();  // zeta_dot [m/s, rad/s]
};
struct PathRegularizer {
  std::vector<PathKnot> knots;  // increasing t, at least one
  void Evaluate(double t, Vector6d* pose, Vector6d* velocity) const;
};

// A motion plan: junction times and states of all six DoFs. Output of the solvers and
// input as the previous solution (eq 4.10) / warm start.
struct MotionPlan {
  std::vector<double> junction_times;  // [s], t_0 = 0
  Eigen::MatrixXd states;              // 18 x (n+1): row 3 d + {0: pos, 1: vel, 2: acc}
  int num_splines() const { return static_cast<int>(junction_times.size()) - 1; }
  double duration() const { return junction_times.empty() ? 0.0 : junction_times.back(); }
  // zeta, zeta_dot, zeta_ddot at time t in [0, duration()] (clamped).
  void Evaluate(double t, Vector6d* pos, Vector6d* vel, Vector6d* acc) const;
  // Monomial coefficients of eq 4.4 of spline k, DoF d (local time).
  Vector6d Coefficients(int k, int d) const;
};

struct MotionInputs {
  gait::ContactSchedule schedule;
  // footholds p_plane_foot [m] per contact phase (entries of swing legs are ignored)
  std::vector<std::array<Eigen::Vector3d, gait::kNumLegs>> p_plane_foot;
  Vector6d zeta_init = Vector6d::Zero();            // zeta_0 of eq 4.11
  Vector6d zeta_dot_init = Vector6d::Zero();        // zeta_dot_0 of eq 4.11
  Eigen::Vector2d v_ref = Eigen::Vector2d::Zero();  // [m/s] reference velocity, plane frame
  double yaw_rate_ref = 0.0;                        // [rad/s] omega_ref,z of eq 4.12
  PathRegularizer path;
  // CoM -> hip (reach centre, MotionConfig::p_com_hip) vectors in the base frame for
  // eq 4.22-4.33, measured on the robot at planning time (the whole-body CoM lies ~5 cm below the base origin and moves
  // with the legs); when absent, MotionConfig::p_com_hip (the base origin taken as the CoM)
  std::optional<std::array<Eigen::Vector3d, gait::kNumLegs>> p_com_hip;
  // previous solution for eq 4.10, evaluated at t + previous_time_offset (nullptr: none)
  const MotionPlan* previous = nullptr;
  double previous_time_offset = 0.0;  // [s]
};

enum class RowType : unsigned char { kPathUpper, kPathLower, kZmp, kKinematicMin, kKinematicMax };

struct ProblemCounts {
  int variables = 0, slacks = 0, splines = 0;
  int equalities = 0, bounds = 0;  // bounds: finite lb/ub entries
  int path_rows = 0, zmp_rows = 0, kinematic_rows = 0;
  int inequalities() const { return path_rows + zmp_rows + kinematic_rows; }
  int linear_inequalities_with_bounds() const { return path_rows + zmp_rows + bounds; }
};

class MotionProblem {
 public:
  // Builds the NLP for these inputs. Throws std::invalid_argument on inconsistent
  // inputs (foothold count, empty regularizer, flight phases without z optimised...).
  void Setup(const MotionConfig& config, const MotionInputs& inputs);

  const ProblemCounts& counts() const { return counts_; }
  int num_variables() const { return n_; }
  int num_inequalities() const { return m_; }
  int num_equalities() const { return static_cast<int>(b_eq_.size()); }
  int num_active_dofs() const { return k_; }
  int num_junctions() const { return nj_; }
  // size of the trailing variable block that no inequality row depends on (0 or the yaw
  // block, see above) and the number of trailing equality rows that touch only it
  int separable_variables() const { return yaw_separable_ ? 3 * nj_ : 0; }
  int separable_equalities() const { return separable_equalities_; }
  const std::vector<double>& junction_times() const { return junction_times_; }

  // objective
  const Eigen::MatrixXd& hessian() const { return Q_; }
  // Q is block-diagonal: one block of 3 num_junctions() per optimised DoF, one 1 x 1
  // block per slack, in variable order (sizes sum to num_variables())
  const std::vector<int>& hessian_block_sizes() const { return hessian_blocks_; }
  const Eigen::VectorXd& linear_term() const { return c_; }
  // y = Q x block by block (x: n; y resized to n, not aliasing x); no allocation when
  // y has size n
  void HessianProduct(const Eigen::VectorXd& x, Eigen::VectorXd* y) const;
  double Objective(const Eigen::VectorXd& x) const;
  // same without allocating: work is a buffer of size n
  double Objective(const Eigen::VectorXd& x, Eigen::VectorXd* work) const;
  void ObjectiveGradient(const Eigen::VectorXd& x, Eigen::VectorXd* grad) const;

  // linear equalities and bounds
  const Eigen::MatrixXd& equality_matrix() const { return A_eq_; }
  const Eigen::VectorXd& equality_rhs() const { return b_eq_; }
  const Eigen::VectorXd& lower_bounds() const { return lb_; }
  const Eigen::VectorXd& upper_bounds() const { return ub_; }

  // inequalities: values h (m) and Jacobian values in the CSR pattern (nnz)
  void EvaluateConstraints(const Eigen::VectorXd& x, Eigen::VectorXd* h, Eigen::VectorXd* jacobian_values,
                           bool weighted = true) const;
  const std::vector<int>& row_ptr() const { return row_ptr_; }
  const std::vector<int>& col_index() const { return col_index_; }
  int jacobian_nnz() const { return static_cast<int>(col_index_.size()); }
  // adds sum_i lambda_i Hess(h_i)(x) to H (n x n, dense); exact second derivatives
  void AddConstraintHessian(const Eigen::VectorXd& x, const Eigen::VectorXd& lambda, Eigen::MatrixXd* H) const;
  // scatters CSR values into a dense m x n matrix whose other entries are zero
  void ScatterJacobian(const Eigen::VectorXd& jacobian_values, Eigen::MatrixXd* J) const;

  // maximum violation of equalities, bounds and inequalities at x (h from EvaluateConstraints)
  double MaxViolation(const Eigen::VectorXd& x, const Eigen::VectorXd& h) const;
  // same without allocating: work_eq is a buffer of size num_equalities()
  double MaxViolation(const Eigen::VectorXd& x, const Eigen::VectorXd& h, Eigen::VectorXd* work_eq) const;

  // introspection for tests and reports
  RowType row_type(int row) const { return rows_[row].type; }
  int row_leg(int row) const { return rows_[row].leg; }
  double row_time(int row) const { return samples_[rows_[row].sample].t_global; }
  // true when the row is linear in x (constant Jacobian): path deviation, and ZMP
  // rows while z is not optimised
  bool row_linear(int row) const {
    return rows_[row].type <= RowType::kPathLower || (rows_[row].type == RowType::kZmp && k_ < 3);
  }
  bool row_softened(int row) const { return rows_[row].slack >= 0 && rows_[row].type >= RowType::kZmp; }
  const Edge& row_edge(int row) const { return rows_[row].edge; }
  const Eigen::Vector3d& row_foot(int row) const { return rows_[row].foot; }
  int slack_index_zmp() const { return slack_zmp_; }
  int slack_index_kinematic() const { return slack_kin_; }
  const Vector6d& final_target() const { return zeta_final_; }

  // x -> plan (all 6 DoFs, fixed ones from the regularizer)
  void ExtractPlan(const Eigen::VectorXd& x, MotionPlan* plan) const;
  // initial guess: the regularizer's trajectory, or `warm` where it covers the horizon
  // (evaluated at t + offset); slacks at the smallest value that satisfies their rows
  void InitialGuess(const MotionPlan* warm, double offset, Eigen::VectorXd* x) const;
  // pose / acceleration of all DoFs at the sample of row `row` for x
  void RowPose(const Eigen::VectorXd& x, int row, Vector6d* zeta, Vector6d* zeta_ddot) const;

  const MotionConfig& config() const { return config_; }

 private:
  struct Sample {
    int segment = 0;
    double t_local = 0.0, t_global = 0.0;
    SplineBasis basis;
    Vector6d pi_pos;  // regularizer at the sample (Hermite-interpolated junction states)
  };
  struct Row {
    RowType type = RowType::kZmp;
    int sample = 0;
    int slack = -1;                                  // column of the slack, -1: none
    int dof = 0;                                     // path rows
    int leg = 0;                                     // kinematic rows
    Edge edge;                                       // ZMP rows
    Eigen::Vector3d foot = Eigen::Vector3d::Zero();  // kinematic rows
  };

  int Column(int dof, int junction, int component) const { return block_base_[dof] + junction * 3 + component; }
  // local states y (6) of DoF d on segment k from x (active) or the regularizer (fixed)
  Vector6d Local(const Eigen::VectorXd& x, int d, int k) const;
  void SamplePose(const Eigen::VectorXd& x, const Sample& s, Vector6d* pos, Vector6d* vel, Vector6d* acc) const;
  // Setup() steps, in this order (each reads what the ones before it set)
  // junction times t_j, spline durations and their contact phases (every phase split
  // into equal parts no longer than max_spline_duration); base_states_ from the
  // regularizer (eq 4.14) at the junctions, acceleration 0
  void SetupSplines(const MotionConfig& config, const MotionInputs& in);
  // column layout: each optimised DoF's junction block, the slacks, the separable yaw
  // block last; n_, slack columns, hessian_blocks_
  void SetupVariables(const MotionConfig& config);
  // Q, c, f0 (from zero) as the sum of the terms below, in this order
  void SetupObjective(const MotionConfig& config, const MotionInputs& in);
  // acceleration (eq 4.9): the exact integral over each spline
  void AddAccelerationCost(const MotionConfig& config);
  // path regularizer (eq 4.14) and previous solution (eq 4.10) at the objective samples
  // (sample-spacing weighted); adds those samples to samples_
  void AddTrackingCost(const MotionConfig& config, const MotionInputs& in);
  // initial state (eq 4.11) and final state (eq 4.12-4.13) at the first and last
  // junction; sets zeta_final_
  void AddBoundaryStateCost(const MotionConfig& config, const MotionInputs& in);
  // slack penalties lambda_lin eps + lambda_quad eps^2 (eq 4.18, eq 4.33)
  void AddSlackPenalties(const MotionConfig& config);
  // lb, ub: final box around zeta_final_ (eq 4.16), slacks >= 0
  void SetupBounds(const MotionConfig& config);
  // A_eq, b_eq: free fall in full-flight phases; the separable yaw block's rows last
  void SetupEqualities(const MotionConfig& config, const gait::ContactSchedule& sched);
  // rows_ (path, ZMP, kinematic, in this order), m_, and the Jacobian's CSR pattern
  void SetupInequalities(const MotionConfig& config, const MotionInputs& in);
  // path deviation (eq 4.17) at junction-aligned samples, for the DoFs with a slack
  void AddPathRows(const MotionConfig& config);
  // ZMP in the support polygon (eq 4.21) outside full flight; the first soft_zmp_rows
  // samples softened (eps_zmp)
  void AddZmpRows(const MotionConfig& config, const MotionInputs& in);
  // kinematic d_min^2 <= h_kin <= d_max^2 (eq 4.22) per stance leg; the first
  // soft_kinematic_rows rows softened (eps_kin, eq 4.33)
  void AddKinematicRows(const MotionConfig& config, const MotionInputs& in);
  // row_ptr_, col_index_: the local states of the row's DoFs, then its slack
  void SetupJacobianPattern();
  void AddJunctionSquare(int d, int j, int component, double target, double w);
  // same_basis: a sample (or -1) whose spline duration and t_local may equal these, so
  // its basis is copied instead of evaluated
  int AddSample(int segment, double t_local, int same_basis = -1);

  MotionConfig config_;
  ZmpModel zmp_model_;
  int k_ = 0, nj_ = 0, n_ = 0, m_ = 0, n_splines_ = 0;
  std::vector<double> junction_times_, durations_;
  std::vector<int> segment_phase_;
  Eigen::MatrixXd base_states_;  // 18 x nj, regularizer junction states
  Eigen::MatrixXd Q_;
  std::vector<int> hessian_blocks_;
  Eigen::VectorXd c_;
  double f0_ = 0.0;
  Eigen::MatrixXd A_eq_;
  Eigen::VectorXd b_eq_, lb_, ub_;
  std::vector<Sample> samples_;
  std::vector<Row> rows_;
  std::vector<int> row_ptr_, col_index_;
  int slack_path_[kNumDofs] = {-1, -1, -1, -1, -1, -1};
  int slack_zmp_ = -1, slack_kin_ = -1;
  int block_base_[kNumDofs] = {0, 0, 0, 0, 0, 0};  // first column of each DoF's block
  int slack_begin_ = 0, slack_end_ = 0;
  bool yaw_separable_ = false;
  int separable_equalities_ = 0;
  Vector6d zeta_final_ = Vector6d::Zero();
  ProblemCounts counts_;
};

}  // namespace stride::motion
