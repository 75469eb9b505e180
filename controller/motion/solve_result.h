// Result of a motion-NLP solve, shared by the SQP solver and the Ipopt reference.
#pragma once

#include <Eigen/Core>

namespace stride::motion {

enum class SolveStatus {
  kConverged,         // step / KKT residual below tolerance and feasible
  kIterationLimit,    // x: last feasible iterate if there was one, else the last iterate
  kTimeLimit,         // same
  kLineSearchFailed,  // no sufficient merit decrease; same fallback
  kQpFailed,          // QP subproblem infeasible / invalid; same fallback
  kIpoptFailed,       // Ipopt returned an error status
};
const char* ToString(SolveStatus status);

struct SolveResult {
  SolveStatus status = SolveStatus::kIterationLimit;
  Eigen::VectorXd x;           // decision vector (see MotionProblem)
  double objective = 0.0;      // f(x)
  double max_violation = 0.0;  // max violation of equalities, bounds, inequalities
  double kkt_residual = 0.0;   // |grad L|_inf at x with the last multipliers (SQP)
  bool feasible = false;       // max_violation <= constraint tolerance
  int iterations = 0;          // SQP or Ipopt iterations
  int qp_iterations = 0;       // total active-set changes over all QPs (SQP)
  double solve_time = 0.0;     // [s] wall clock
};

}  // namespace stride::motion
