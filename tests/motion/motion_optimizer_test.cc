// MotionOptimizer backend selection by config; the SQP solve path does not allocate.
#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

#include "config/strict_yaml.h"
#include "motion/motion_optimizer.h"
#include "motion_solver_checks.h"
#include "test_support/malloc_counter.h"

namespace stride::motion {
namespace {

using namespace testing;  // NOLINT

std::string ConfigWithBackend(const std::string& backend) {
  std::ifstream in(SourcePath("config/motion/motion_optimizer.yaml"));
  std::stringstream text;
  text << in.rdbuf();
  std::string s = text.str();
  const std::string key = "backend: sqp";
  const size_t at = s.find(key);
  EXPECT_NE(at, std::string::npos);
  s.replace(at, key.size(), "backend: " + backend);
  const std::string path = std::string(STRIDE_BINARY_DIR) + "/motion_backend_" + backend + ".yaml";
  std::ofstream(path) << s;
  return path;
}

TEST(MotionOptimizer, BackendSelectedByConfigGivesTheSameOptimum) {
  MotionOptimizer sqp = MotionOptimizer::FromFile(ConfigWithBackend("sqp"));
  MotionOptimizer ipopt = MotionOptimizer::FromFile(ConfigWithBackend("ipopt"));
  ASSERT_EQ(sqp.backend(), Backend::kSqp);
  ASSERT_EQ(ipopt.backend(), Backend::kIpopt);
  const MotionInputs in = MakeSyntheticInputs(gait::BuildContactSchedule(Gait("trot")), SyntheticOptions{});
  MotionPlan plan_sqp, plan_ipopt;
  Compared c;
  ASSERT_EQ(sqp.Plan(in, nullptr, 0.0, &plan_sqp, &c.sqp), SolveStatus::kConverged);
  ASSERT_EQ(ipopt.Plan(in, nullptr, 0.0, &plan_ipopt, &c.ipopt), SolveStatus::kConverged);
  // the dispatch really went to two solvers: only the SQP runs QP active-set iterations
  EXPECT_GT(c.sqp.qp_iterations, 0);
  EXPECT_EQ(c.ipopt.qp_iterations, 0);
  ExpectSqpMatchesIpopt(c, "MotionOptimizer trot");
  ASSERT_EQ(plan_sqp.num_splines(), plan_ipopt.num_splines());
  EXPECT_LT((plan_sqp.states - plan_ipopt.states).cwiseAbs().maxCoeff(), 1e-3);
}

TEST(MotionOptimizer, RejectsUnknownBackend) {
  EXPECT_THROW(MotionOptimizer::FromFile(ConfigWithBackend("osqp")), config::ConfigError);
}

// Proof for the planner thread: once the pool slots of the gait's problem shapes exist,
// a warm replan's SqpSolver::Solve makes no heap allocation (problem setup and
// Configure are outside the counted region: they build the new problem).
class SqpNoAllocation : public ::testing::TestWithParam<std::tuple<std::string, int>> {};

TEST_P(SqpNoAllocation, WarmReplanSolveDoesNotAllocate) {
  if (!stride::testing::kMallocCounterAvailable) GTEST_SKIP() << "malloc counter unavailable (sanitizer build)";
  const auto [gait_name, column] = GetParam();
  // (constraint_hessian refactorises H every iteration; the QP's FactorizeHessian may use
  // Eigen heap scratch, so that option is outside this guarantee)
  const MotionConfig cfg = ColumnConfig(TableColumns()[column]);
  const gait::GaitPattern g = Gait(gait_name);
  const double dt = 0.05;
  SqpSolver sqp;
  MotionPlan previous;
  SolveResult r;
  int counted = 0;
  for (int step = 0; step < 40; ++step) {
    const gait::ContactSchedule s = gait::BuildContactSchedule(g, step * dt / g.stride_duration, g.horizon);
    MotionInputs in = MakeSyntheticInputs(s, SyntheticOptions{});
    if (step > 0) ShiftForReplan(previous, dt, &in);
    MotionProblem p;
    p.Setup(cfg, in);
    Eigen::VectorXd x0;
    p.InitialGuess(step > 0 ? &previous : nullptr, dt, &x0);
    const int configured_before = sqp.qp_configurations();
    sqp.Configure(p, cfg.sqp);
    r.x.resize(p.num_variables());
    const bool warm = step > 0 && sqp.qp_configurations() == configured_before;
    size_t allocations = 0;
    {
      stride::testing::MallocCounter counter;
      sqp.Solve(p, x0, &r);
      allocations = counter.count();
    }
    ASSERT_EQ(r.status, SolveStatus::kConverged) << gait_name << " step " << step;
    if (warm) {
      EXPECT_EQ(allocations, 0u) << gait_name << " step " << step;
      ++counted;
    }
    p.ExtractPlan(r.x, &previous);
  }
  EXPECT_GT(counted, 20) << "too few replans reused a pool slot";
}

INSTANTIATE_TEST_SUITE_P(Gaits, SqpNoAllocation,
                         ::testing::Combine(::testing::Values("trot", "flying_trot", "static_walk"),
                                            ::testing::Values(2, 5)));

}  // namespace
}  // namespace stride::motion
