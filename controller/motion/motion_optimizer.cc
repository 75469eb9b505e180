#include "motion/motion_optimizer.h"

#include "motion/ipopt_backend.h"

namespace stride::motion {

MotionOptimizer::MotionOptimizer(const MotionConfig& config) : config_(config) { Validate(config_); }

MotionOptimizer MotionOptimizer::FromFile(const std::string& path) { return MotionOptimizer(LoadMotionConfig(path)); }

SolveStatus MotionOptimizer::Plan(const MotionInputs& inputs, const MotionPlan* warm, double warm_offset,
                                  MotionPlan* plan, SolveResult* result) {
  problem_.Setup(config_, inputs);
  problem_.InitialGuess(warm, warm_offset, &x0_);
  switch (config_.backend) {
    case Backend::kSqp:
      sqp_.Configure(problem_, config_.sqp);
      sqp_.Solve(problem_, x0_, result);
      break;
    case Backend::kIpopt: SolveWithIpopt(problem_, x0_, config_.ipopt, result); break;
  }
  problem_.ExtractPlan(result->x, plan);
  return result->status;
}

}  // namespace stride::motion
