// SQP against Ipopt and against physics; slacks; replanning.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <sstream>

#include "config/strict_yaml.h"

#include "motion_solver_checks.h"

namespace stride::motion {
namespace {

using namespace testing;  // NOLINT

TEST(MotionConfig, LoadsAndRejectsUnknownKeys) {
  const MotionConfig cfg = DefaultConfig();
  EXPECT_EQ(cfg.dofs, DofSet::kAll);
  const std::string path = std::string(STRIDE_BINARY_DIR) + "/bad_motion.yaml";
  {
    std::ifstream in(SourcePath("config/motion/motion_optimizer.yaml"));
    std::stringstream text;
    text << in.rdbuf();
    std::string s = text.str();
    s.insert(s.find("  zmp_samples"), "  zmp_sampels: 3\n");
    std::ofstream(path) << s;
  }
  try {
    LoadMotionConfig(path);
    FAIL();
  } catch (const config::ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("zmp_sampels"), std::string::npos) << e.what();
  }
}

TEST(MotionConfig, BadValueNamesFileAndLineOfTheValue) {
  std::ifstream in(SourcePath("config/motion/motion_optimizer.yaml"));
  std::stringstream text;
  text << in.rdbuf();
  std::string s = text.str();
  const size_t key = s.find("  kinematic_weights:");
  ASSERT_NE(key, std::string::npos);
  s.replace(s.find('[', key), s.find(']', key) - s.find('[', key) + 1, "[1, 1, 2, 1, 1, 1]");
  const std::string path = std::string(STRIDE_BINARY_DIR) + "/bad_motion_value.yaml";
  std::ofstream(path) << s;
  // the error names the line of the bad entry itself
  const int line = static_cast<int>(std::count(s.begin(), s.begin() + key, '\n')) + 1;
  try {
    LoadMotionConfig(path);
    FAIL();
  } catch (const config::ConfigError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("bad_motion_value.yaml:" + std::to_string(line) + ":"), std::string::npos) << msg;
    EXPECT_NE(msg.find("kinematic_weights"), std::string::npos) << msg;
  }
}

// Table 6.2 columns for the default-run gaits; every gait is in test_motion_long.
class SqpVsIpopt : public ::testing::TestWithParam<std::tuple<std::string, int>> {};

TEST_P(SqpVsIpopt, SameOptimumAndPhysicallyValid) {
  const auto [gait_name, column] = GetParam();
  const TableColumn col = TableColumns()[column];
  if (IsFlying(gait_name) && col.dofs == DofSet::kXy) GTEST_SKIP() << "flight needs z";
  const MotionConfig cfg = ColumnConfig(col);
  const gait::ContactSchedule s = gait::BuildContactSchedule(Gait(gait_name));
  MotionProblem p;
  p.Setup(cfg, MakeSyntheticInputs(s, SyntheticOptions{}));
  const Compared c = SolveBoth(p, cfg);
  const std::string what = gait_name + " / " + col.name;
  ExpectSqpMatchesIpopt(c, what);
  ExpectPhysicallyValid(p, c.sqp.x, what);
}

INSTANTIATE_TEST_SUITE_P(DefaultGaits, SqpVsIpopt,
                         ::testing::Combine(::testing::Values("trot", "flying_trot"), ::testing::Range(0, 6)));

// the kinematic constraint is active and respected on a tall regularizer: without it the
// legs would over-extend
TEST(Kinematics, ConstraintBindsOnTallRegularizer) {
  MotionConfig cfg = DefaultConfig();
  const gait::ContactSchedule s = gait::BuildContactSchedule(Gait("trot"));
  SyntheticOptions o;
  o.height = 0.62;
  const MotionInputs in = MakeSyntheticInputs(s, o);
  auto max_distance = [&](const MotionProblem& p, const Eigen::VectorXd& x) {
    MotionPlan plan;
    p.ExtractPlan(x, &plan);
    double worst = 0.0;
    for (int r = 0; r < p.num_inequalities(); ++r) {
      if (p.row_type(r) != RowType::kKinematicMax || p.row_softened(r)) continue;
      Vector6d pos;
      plan.Evaluate(p.row_time(r), &pos, nullptr, nullptr);
      const Eigen::Matrix3d R = RotationZyx(pos[3], pos[4], pos[5]);
      worst = std::max(worst, (pos.head<3>() + R * cfg.p_com_hip[p.row_leg(r)] - p.row_foot(r)).norm());
    }
    return worst;
  };
  MotionProblem with;
  with.Setup(cfg, in);
  const Compared c = SolveBoth(with, cfg);
  ExpectSqpMatchesIpopt(c, "tall trot");
  EXPECT_LE(max_distance(with, c.sqp.x), cfg.d_max + 1e-6);
  EXPECT_GT(max_distance(with, c.sqp.x), cfg.d_max - 1e-3);  // active

  MotionConfig off = cfg;
  off.kinematic_constraints = false;
  MotionProblem without;
  without.Setup(off, in);
  Eigen::VectorXd x0;
  without.InitialGuess(nullptr, 0, &x0);
  SqpSolver sqp;
  sqp.Configure(without, off.sqp);
  SolveResult r;
  sqp.Solve(without, x0, &r);
  ASSERT_EQ(r.status, SolveStatus::kConverged);
  // same rows evaluated on the unconstrained solution: over-extended
  MotionProblem with_rows;
  with_rows.Setup(cfg, in);
  // (the variable layouts differ: yaw is a separable trailing block without kinematics)
  MotionPlan plan_without;
  without.ExtractPlan(r.x, &plan_without);
  Eigen::VectorXd x_ext;
  with_rows.InitialGuess(&plan_without, 0.0, &x_ext);
  EXPECT_GT(max_distance(with_rows, x_ext), cfg.d_max + 0.005);
}

TEST(Slacks, InfeasibleInitialStateIsAbsorbed) {
  MotionConfig cfg = DefaultConfig();
  cfg.soft_zmp_rows = 6;
  const gait::ContactSchedule s = gait::BuildContactSchedule(Gait("trot"));
  SyntheticOptions o;
  o.initial_offset << 0.0, 0.25, 0.14, 0.0, 0.0, 0.0;  // outside the support line, legs stretched
  MotionProblem p;
  p.Setup(cfg, MakeSyntheticInputs(s, o));
  const Compared c = SolveBoth(p, cfg);
  ExpectSqpMatchesIpopt(c, "infeasible start");
  ExpectPhysicallyValid(p, c.sqp.x, "infeasible start");
  EXPECT_GT(c.sqp.x[p.slack_index_kinematic()] + c.sqp.x[p.slack_index_zmp()], 1e-4);
  // and the hard problem (no softening) cannot follow the initial state as closely
  MotionConfig hard = cfg;
  hard.soft_zmp_rows = 0;
  hard.soft_kinematic_rows = 0;
  MotionProblem ph;
  ph.Setup(hard, MakeSyntheticInputs(s, o));
  const Compared ch = SolveBoth(ph, hard);
  EXPECT_GT(ch.ipopt.objective, c.ipopt.objective);
}

// What the warm start reduces is the QP work: the SQP iteration counts mostly tie (2-3
// either way: the first QP already finds the active set), while the number of QP
// active-set changes (dual iterations, SolveResult::qp_iterations) summed over the
// replans drops. Warm = previous plan as initial guess and the previous replan's QP
// active set (SqpSolver pool slot of the same shape); cold = regularizer and empty
// active set, fresh solver.
TEST(Replanning, WarmStartNeedsFewerQpActiveSetChangesThanColdStart) {
  const MotionConfig cfg = DefaultConfig();
  const gait::GaitPattern g = Gait("trot");
  const double dt = 0.05;
  MotionPlan previous;
  int warm_total = 0, cold_total = 0, warm_sqp = 0, cold_sqp = 0;
  SqpSolver warm_solver;
  for (int step = 0; step < 6; ++step) {
    const double t0 = step * dt;
    const gait::ContactSchedule s = gait::BuildContactSchedule(g, t0 / g.stride_duration, g.horizon);
    SyntheticOptions o;
    MotionInputs in = MakeSyntheticInputs(s, o);
    if (step > 0) {
      // state measured on the previous plan; regularizer shifted with the robot
      Vector6d pos, vel;
      previous.Evaluate(dt, &pos, &vel, nullptr);
      const Vector6d shift = pos - in.zeta_init;
      for (PathKnot& k : in.path.knots) k.pose.head<2>() += shift.head<2>();
      for (auto& feet : in.p_plane_foot) {
        for (auto& f : feet) f.head<2>() += shift.head<2>();
      }
      in.zeta_init = pos;
      in.zeta_dot_init = vel;
      in.previous = &previous;
      in.previous_time_offset = dt;
    }
    MotionProblem p;
    p.Setup(cfg, in);
    Eigen::VectorXd x_cold, x_warm;
    p.InitialGuess(nullptr, 0.0, &x_cold);
    p.InitialGuess(step > 0 ? &previous : nullptr, dt, &x_warm);
    SqpSolver cold;
    cold.Configure(p, cfg.sqp);
    SolveResult rc, rw;
    cold.Solve(p, x_cold, &rc);
    warm_solver.Configure(p, cfg.sqp);
    warm_solver.Solve(p, x_warm, &rw);
    ASSERT_EQ(rc.status, SolveStatus::kConverged);
    ASSERT_EQ(rw.status, SolveStatus::kConverged);
    EXPECT_NEAR(rc.objective, rw.objective, 1e-4 * std::abs(rc.objective));
    if (step > 0) {
      // SQP iterations may tie (about 3 either way); the active-set work must drop
      EXPECT_LE(rw.iterations, rc.iterations);
      warm_total += rw.qp_iterations;
      cold_total += rc.qp_iterations;
      warm_sqp += rw.iterations;
      cold_sqp += rc.iterations;
    }
    p.ExtractPlan(rw.x, &previous);
  }
  EXPECT_LT(warm_total, cold_total) << "warm " << warm_total << " cold " << cold_total;
  EXPECT_LE(warm_sqp, cold_sqp);
  std::printf("replanning: QP active-set changes warm %d cold %d, SQP iterations warm %d cold %d\n", warm_total,
              cold_total, warm_sqp, cold_sqp);
}

// The constraint Hessian (thesis: future work) keeps the same optimum as Ipopt; it
// must not take more SQP iterations than the objective Hessian alone.
TEST(Sqp, ConstraintHessianMatchesIpoptInNoMoreIterations) {
  for (const std::string gait_name : {"trot", "static_walk"}) {
    for (const int column : {2, 5}) {
      MotionConfig cfg = ColumnConfig(TableColumns()[column]);
      const gait::ContactSchedule s = gait::BuildContactSchedule(Gait(gait_name));
      MotionProblem p;
      p.Setup(cfg, MakeSyntheticInputs(s, SyntheticOptions{}));
      const Compared plain = SolveBoth(p, cfg);
      cfg.sqp.constraint_hessian = true;
      const Compared exact = SolveBoth(p, cfg);
      const std::string what = gait_name + " column " + std::to_string(column);
      ExpectSqpMatchesIpopt(exact, what + " constraint Hessian");
      EXPECT_LE(exact.sqp.iterations, plain.sqp.iterations) << what;
      std::printf("%s: SQP iterations %d -> %d with the constraint Hessian\n", what.c_str(), plain.sqp.iterations,
                  exact.sqp.iterations);
    }
  }
}

TEST(Sqp, IterationLimitReturnsLastFeasibleIterateWithStatus) {
  MotionConfig cfg = DefaultConfig();
  cfg.sqp.max_iterations = 1;
  const gait::ContactSchedule s = gait::BuildContactSchedule(Gait("pace"));
  MotionProblem p;
  p.Setup(cfg, MakeSyntheticInputs(s, SyntheticOptions{}));
  Eigen::VectorXd x0;
  p.InitialGuess(nullptr, 0, &x0);
  SqpSolver sqp;
  sqp.Configure(p, cfg.sqp);
  SolveResult r;
  sqp.Solve(p, x0, &r);
  EXPECT_NE(r.status, SolveStatus::kConverged);
  EXPECT_EQ(r.iterations, 1);
  EXPECT_EQ(r.x.size(), p.num_variables());
}

// the shipped file is the truth (the defaults had drifted: slack penalties, SQP
// tolerances, the Ipopt Hessian)
TEST(MotionConfig, DefaultsEqualTheShippedFile) {
  const MotionConfig shipped = DefaultConfig();
  const MotionConfig defaults;
  EXPECT_EQ(defaults.soft_penalty, shipped.soft_penalty);
  EXPECT_EQ(defaults.sqp, shipped.sqp);
  EXPECT_EQ(defaults.ipopt, shipped.ipopt);
  EXPECT_TRUE(defaults == shipped);
}

TEST(MotionConfig, NumbersOutOfRangeNameKeyAndRange) {
  std::ifstream in(SourcePath("config/motion/motion_optimizer.yaml"));
  std::stringstream buffer;
  buffer << in.rdbuf();
  std::string text = buffer.str();
  text.replace(text.find("step_tolerance: 1.0e-4"), 22, "step_tolerance: .nan  ");
  const std::string path = ::testing::TempDir() + "/motion_nan.yaml";
  std::ofstream(path) << text;
  try {
    LoadMotionConfig(path);
    FAIL();
  } catch (const config::ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("motion_nan.yaml:49:19: 'sqp.step_tolerance' = nan must be > 0"),
              std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace stride::motion
