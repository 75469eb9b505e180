// SQP solver for the motion NLP (thesis eq 4.7), on the project's dense QP solver.
//
// Each iteration solves the QP
//   min_d 1/2 d' H d + grad f(x)' d
//   s.t. A_eq d = b_eq - A_eq x,  J(x) d >= -h(x),  lb - x <= d <= ub - x
// with H = Q (the constant objective Hessian; optionally minus sum lambda_i Hess h_i,
// settings.constraint_hessian) and J(x) the inequality Jacobian (kinematic rows with the
// weighted gradient of eq 4.32). Bounds go to the QP as simple bounds.
//
// Separable variables (MotionProblem::separable_variables(): the yaw block when no row
// depends on it) are solved once per Solve() by their own small QP (objective, bounds,
// free-fall equalities), and the SQP iterates on the coupled prefix only: a smaller QP
// (5/6 of the variables for 6 DoFs) with the same solution.
//
// Reuse (what makes replanning cheap):
//  - QP workspaces are kept per problem shape (n, n_eq, m) in a small pool, so a
//    receding-horizon sequence whose shape cycles through a few values (the contact
//    schedule shifts) stops allocating after the first cycle;
//  - the QP factorises the block-diagonal Hessian block by block (one block per DoF, one
//    per slack: MotionProblem::hessian_block_sizes()) and keeps every block that is
//    unchanged (bitwise) since the slot's last factorisation, across SQP iterations and
//    across Solve() calls;
//  - the QP active set is warm-started from the previous SQP iteration, and the first
//    QP of a Solve() from the previous Solve()'s last QP when that plan had the same
//    shape (same slot), or from SetWarmStartActiveSet(). A slot's set from an older plan
//    (the shape changed in between: the contact schedule moved, so its row ids name
//    other samples and edges) is not used: the first QP starts cold, which costs fewer
//    active-set changes than adding such a set and dropping most of it (bench_motion,
//    static walk without four-leg stance, xy). Warm-start rows are ordered linear rows
//    (constant normals: path deviation, linear ZMP, bounds) first, nonlinear ones last,
//    so a QP solver that keeps the unchanged prefix of its factorisation can reuse it.
// A problem whose inequality rows are all linear (DoFs xy) is a convex QP: the first
// QP step is its solution and is taken without line search or re-linearisation.
// Step acceptance otherwise: backtracking line search on the L1 exact-penalty merit
//   phi(x) = f(x) + mu (|A_eq x - b_eq|_1 + sum max(0, -h_i(x)) + bound violation),
//   mu >= penalty_factor |multipliers|_inf.
// Termination: feasible and (|d|_inf <= step_tolerance (1 + |x|_inf) or KKT residual <=
// kkt_tolerance); iteration and wall-time limits return the last feasible iterate with
// its status (SolveResult).
//
// Lifecycle: Configure() may allocate (a new shape: pool slot and workspaces; a new
// Hessian: O(n^3) factorisation). Solve() does not allocate (tests/motion proves it)
// when result->x already has size n, except with constraint_hessian (the per-iteration
// FactorizeHessian of the QP may use Eigen heap scratch).
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <vector>

#include "motion/motion_config.h"
#include "motion/motion_problem.h"
#include "motion/solve_result.h"
#include "qp/dense_qp.h"

namespace stride::motion {

class SqpSolver {
 public:
  static constexpr int kPoolSize = 4;  // problem shapes kept at once

  // Selects (or creates) the pool slot for `problem`'s shape, sizes the workspaces and
  // factorises the Hessian unless the slot's factorisation is of the same Hessian.
  void Configure(const MotionProblem& problem, const SqpSettings& settings);

  // Solves from x0 (size problem.num_variables()). `problem` must be the configured one
  // (or have identical sizes and Hessian).
  SolveStatus Solve(const MotionProblem& problem, const Eigen::VectorXd& x0, SolveResult* result);

  // Active set (QP inequality ids: rows, then lower / upper bounds of the variables,
  // see qp/dense_qp.h) to try first in the first QP of the next Solve(). Ids out of
  // range are ignored. Without it the slot's previous active set is used.
  void SetWarmStartActiveSet(const std::vector<int>& ids);
  // The next Solve() starts its first QP from an empty active set (a cold start; the
  // workspaces and factorisations stay).
  void ClearWarmStartActiveSet();

  bool hessian_reused() const { return hessian_reused_; }
  // the QP solver of the last iteration (active set, multipliers), for introspection
  const qp::DenseQpSolver& qp() const { return slots_[current_].qp; }
  // how many QP workspaces were (re)configured since construction (allocation events)
  int qp_configurations() const { return qp_configurations_; }

 private:
  struct Slot {
    int n = -1, n_eq = -1, m = -1;  // of the coupled QP
    int n_s = -1, n_eq_s = -1;      // separable block
    qp::DenseQpSolver qp;
    qp::DenseQpSolver qp_separable;
    Eigen::MatrixXd H_separable;
    bool separable_factorized = false;
    Eigen::MatrixXd H;           // factorised Hessian (objective + regularisation)
    Eigen::MatrixXd H_modified;  // with the constraint Hessian (allocated on demand)
    bool factorized = false;
    bool hessian_modified = false;  // the QP holds the factorisation of H_modified
    bool has_active_set = false;
    uint64_t last_use = 0;
  };

  // kkt_ and eq_work_ serve as scratch here
  double Merit(const MotionProblem& p, const Eigen::VectorXd& x, const Eigen::VectorXd& h, double mu);
  double EqualityL1(const MotionProblem& p, const Eigen::VectorXd& x);
  SolveStatus FinishEarly(const MotionProblem& p, SolveStatus status, SolveResult* result);
  // J_ (top-left m x n block) from CSR values; entries outside the pattern stay zero
  void ScatterJacobian(const MotionProblem& p);
  // out(0:n) -= J' y over the CSR values jac_ (coupled columns; rows with y_i = 0 skipped)
  void SubtractJacobianTransposeProduct(const MotionProblem& p, const Eigen::VectorXd& y, Eigen::VectorXd* out) const;
  // active set of the last QP, ordered linear rows and bounds first, as warm start
  void OrderWarmStart(const MotionProblem& p, qp::DenseQpSolver& qp);

  // Steps of Solve(); none allocates (FactorizeLagrangianHessian aside, see above).
  // Restores the QP's factorisation of H (undoing an earlier Lagrangian Hessian) and
  // sets the first QP's warm start: SetWarmStartActiveSet()'s ids, else the previous
  // Solve()'s last active set when it used this slot, else none.
  void PrepareFirstQp(const MotionProblem& p, Slot& slot);
  // x_'s separable block += the step of its own QP (objective, bounds, free-fall
  // equalities: exact in one solve); false when its Hessian did not factorise or the
  // QP failed.
  bool SolveSeparableBlock(const MotionProblem& p, Slot& slot);
  // |kkt_ - J' y_in - A_eq' y_eq - z|_inf over the coupled variables, with the last
  // QP's multipliers; kkt_ holds the gradient term on entry and is overwritten.
  double KktResidual(const MotionProblem& p, const qp::DenseQpSolver& qp);
  // Factorises H + sum_i (-y_i) Hess h_i(x_) (y: the last QP's inequality multipliers)
  // into the QP, shifting its diagonal until the factorisation succeeds
  // (settings.constraint_hessian).
  void FactorizeLagrangianHessian(const MotionProblem& p, Slot& slot);
  // The QP subproblem at x_ (see above), linearised by the caller into h_, J_, grad_;
  // its step goes to step_ (zero on the separable block).
  qp::QpStatus SolveQpStep(const MotionProblem& p, qp::DenseQpSolver& qp);
  // max(mu, penalty_factor |multipliers of the last QP|_inf)
  double PenaltyParameter(const qp::DenseQpSolver& qp, double mu) const;
  // Backtracking (Armijo) on the L1 merit phi along step_ from x_; true with the
  // accepted point in x_trial_, false once the step falls below min_step.
  bool LineSearch(const MotionProblem& p, double mu);
  // h_ += J step_ from the CSR values jac_: h at x + d, exact when every row is linear.
  void AddLinearizedStep(const MotionProblem& p);

  SqpSettings settings_;
  std::array<Slot, kPoolSize> slots_;
  int current_ = 0;
  int last_solved_slot_ = -1;  // slot of the previous Solve(): its active set is the warm start
  uint64_t use_counter_ = 0;
  int qp_configurations_ = 0;
  Eigen::MatrixXd J_;  // capacity storage; the problem's Jacobian is its top-left block
  Eigen::VectorXd h_, h_trial_, jac_, grad_, step_, x_, x_trial_, b_eq_, b_in_, lb_, ub_;
  Eigen::VectorXd x_feasible_, kkt_, eq_work_, neg_lambda_, step_c_;
  Eigen::VectorXd g_s_, b_eq_s_, lb_s_, ub_s_, d_s_, b_none_;
  Eigen::MatrixXd A_none_, H_constraint_;
  int n_full_ = -1, n_eq_full_ = -1, n_s_ = -1, n_eq_s_ = -1;
  std::vector<int> warm_linear_, warm_nonlinear_;
  std::vector<int> hessian_blocks_;  // of the coupled QP
  std::vector<int> explicit_warm_;
  bool explicit_warm_pending_ = false;
  bool hessian_reused_ = false;
  bool linear_rows_ = false;  // every inequality row linear (e.g. xy: ZMP with z fixed)
  int n_ = -1, m_ = -1, n_eq_ = -1;
  std::vector<int> last_row_ptr_, last_col_index_;  // pattern currently scattered in J_
  std::vector<int> qp_row_ptr_, qp_col_index_;      // its coupled columns, for the QP
};

}  // namespace stride::motion
