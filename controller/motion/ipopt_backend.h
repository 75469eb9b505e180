// Reference backend: the motion NLP (MotionProblem) solved by Ipopt through a TNLP
// built on the same callbacks as the SQP (objective, gradient, equalities, bounds,
// inequalities with the same — by default weighted, eq 4.32 — Jacobian). Hessian:
// limited-memory (default) or exact (objective Hessian plus the constraint Hessians of
// MotionProblem::AddConstraintHessian; only meaningful with unit kinematic weights).
// Not real-time safe: used in tests and benchmarks.
#pragma once

#include <Eigen/Core>

#include "motion/motion_config.h"
#include "motion/motion_problem.h"
#include "motion/solve_result.h"

namespace stride::motion {

SolveStatus SolveWithIpopt(const MotionProblem& problem, const Eigen::VectorXd& x0, const IpoptSettings& settings,
                           SolveResult* result);

}  // namespace stride::motion
