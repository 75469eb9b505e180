// SQP solver for the motion NLP (thesis eq 4.7), on the project's dense QP solver.
//
// Each iteration solves the QP
//   min_d 1/2 d' H d + grad f(x)' d
//   s.t. A_eq d = b_eq - A_eq x,  J(x) d >= -h(x),  lb - x <= d <= ub - x
// with H = Q (the constant objective Hessian; optionally minus sum lambda_i Hess h_i,
// settings.constraint_hessian) and J(x) the inequality Jacobian (kinematic rows with the
// weighted gradient of eq 4.32). The QP Hessian factorisation is computed once per
// Configure() and reused by every iteration (and by later Solve() calls on a problem
// with the same Hessian); the QP active set is warm-started from the previous QP.
// Step acceptance: backtracking line search on the L1 exact-penalty merit
//   phi(x) = f(x) + mu (|A_eq x - b_eq|_1 + sum max(0, -h_i(x)) + bound violation),
//   mu >= penalty_factor |multipliers|_inf.
// Termination: feasible and (|d|_inf <= step_tolerance (1 + |x|_inf) or KKT residual <=
// kkt_tolerance); iteration and wall-time limits return the last feasible iterate with
// its status (SolveResult).
//
// Lifecycle: Configure() allocates (O(n^3) factorisation); Solve() reuses all buffers
// and does not allocate for a problem of the configured sizes (except result.x when
// its size differs).
#pragma once

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <vector>

#include "motion/motion_config.h"
#include "motion/motion_problem.h"
#include "motion/solve_result.h"
#include "qp/dense_qp.h"

namespace stride::motion {

class SqpSolver {
 public:
  // Sizes the workspaces for `problem` and factorises its Hessian. The factorisation is
  // skipped when the Hessian equals the one of the previous Configure() (replanning).
  void Configure(const MotionProblem& problem, const SqpSettings& settings);

  // Solves from x0 (size problem.num_variables()). `problem` must be the configured one
  // (or have identical sizes and Hessian).
  SolveStatus Solve(const MotionProblem& problem, const Eigen::VectorXd& x0,
                    SolveResult* result);

  bool hessian_reused() const { return hessian_reused_; }

 private:
  double Merit(const MotionProblem& p, const Eigen::VectorXd& x, const Eigen::VectorXd& h,
               double mu) const;

  SqpSettings settings_;
  qp::DenseQpSolver qp_;
  Eigen::MatrixXd H_, H_factored_, J_;
  Eigen::VectorXd h_, h_trial_, jac_, grad_, step_, x_, x_trial_, b_eq_, b_in_, lb_, ub_;
  Eigen::VectorXd x_feasible_, kkt_;
  bool hessian_reused_ = false;
  int n_ = -1, m_ = -1, n_eq_ = -1;
};

}  // namespace stride::motion
