// The CoM motion optimizer as the planner uses it: builds the NLP of motion_problem.h
// for the given inputs and solves it with the backend selected by MotionConfig::backend
// (`backend: sqp | ipopt` in config/motion/motion_optimizer.yaml). The SQP is the
// controller's backend; Ipopt is the reference (tests, benchmarks, debugging).
//
// Lifecycle: construct (validates the config, may throw std::invalid_argument) ->
// Plan() per replan. Plan() rebuilds the problem (allocates), then solves; with the
// SQP backend the solver's workspaces, Hessian factorisation and active set persist
// across Plan() calls (see sqp_solver.h). Not real-time safe: run it in the planner
// thread.
#pragma once

#include <string>

#include "motion/motion_config.h"
#include "motion/motion_problem.h"
#include "motion/solve_result.h"
#include "motion/sqp_solver.h"

namespace stride::motion {

class MotionOptimizer {
 public:
  explicit MotionOptimizer(const MotionConfig& config);
  // Loads the config from strict YAML (LoadMotionConfig) and constructs.
  static MotionOptimizer FromFile(const std::string& path);

  // Plans over inputs.schedule. Initial guess: `warm` (the previous plan, evaluated at
  // t + warm_offset [s]) where it covers the horizon, else the path regularizer.
  // Writes the plan (all six DoFs) and the solve result; returns result->status.
  SolveStatus Plan(const MotionInputs& inputs, const MotionPlan* warm, double warm_offset, MotionPlan* plan,
                   SolveResult* result);

  Backend backend() const { return config_.backend; }
  const MotionConfig& config() const { return config_; }
  // the problem of the last Plan()
  const MotionProblem& problem() const { return problem_; }

 private:
  MotionConfig config_;
  MotionProblem problem_;
  SqpSolver sqp_;
  Eigen::VectorXd x0_;
};

}  // namespace stride::motion
