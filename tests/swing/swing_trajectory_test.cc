#include "swing/swing_trajectory.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>

#include "test_support/malloc_counter.h"
#include "test_support/test_paths.h"

namespace stride::swing {
namespace {

constexpr double kT = 0.4;

SwingConfig Config() {
  SwingConfig c;  // apex 0.10 at mid-swing, freeze 0.03 s, ascent replan window 0.02 s
  c.apex_height_m = 0.10;
  c.clearance_margin_m = 0.08;
  return c;
}

void ExpectNear(const Eigen::Vector3d& a, const Eigen::Vector3d& b, double tol, const std::string& what) {
  EXPECT_LT((a - b).norm(), tol) << what << ": " << a.transpose() << " vs " << b.transpose();
}

TEST(SwingTrajectory, BoundaryConditions) {
  SwingTrajectory s;
  s.Configure(Config());
  const Eigen::Vector3d p0(0.38, 0.30, 0.0), p1(0.52, 0.28, 0.05);
  ASSERT_EQ(s.Start(p0, p1, kT), SwingStatus::kOk);
  const SwingState a = s.Evaluate(0.0), b = s.Evaluate(kT);
  ExpectNear(a.p_world_foot, p0, 1e-12, "lift-off position");
  ExpectNear(a.v_world_foot, Eigen::Vector3d::Zero(), 1e-12, "lift-off velocity");
  ExpectNear(a.a_world_foot, Eigen::Vector3d::Zero(), 1e-10, "lift-off acceleration");
  ExpectNear(b.p_world_foot, p1, 1e-12, "touch-down position");
  ExpectNear(b.v_world_foot, Eigen::Vector3d::Zero(), 1e-10, "touch-down velocity");
  ExpectNear(b.a_world_foot, Eigen::Vector3d::Zero(), 1e-8, "touch-down acceleration");
  // after touch-down the foot rests at the target
  ExpectNear(s.Evaluate(kT + 1.0).p_world_foot, p1, 1e-12, "after touch-down");
}

TEST(SwingTrajectory, ApexHeightAndMonotoneFlanks) {
  SwingTrajectory s;
  s.Configure(Config());
  s.Start({0, 0, 0.0}, {0.2, 0, 0.0}, kT);
  const SwingState apex = s.Evaluate(0.5 * kT);
  EXPECT_NEAR(apex.p_world_foot.z(), 0.10, 1e-12);
  EXPECT_NEAR(apex.v_world_foot.z(), 0.0, 1e-12);
  EXPECT_NEAR(apex.a_world_foot.z(), -24.0 * 0.10 / (kT * kT), 1e-9);
  double last = 0.0, highest = 0.0;
  for (int k = 1; k <= 400; ++k) {
    const double t = kT * k / 400.0;
    const double z = s.Evaluate(t).p_world_foot.z();
    if (t <= 0.5 * kT) {
      EXPECT_GE(z, last - 1e-12) << t;
    }
    if (t >= 0.5 * kT + 1e-12) {
      EXPECT_LE(z, last + 1e-12) << t;
    }
    highest = std::max(highest, z);
    last = z;
  }
  EXPECT_NEAR(highest, 0.10, 1e-12);
  // step up 0.15: apex 0.10 above the target, never below the lift-off height
  s.Start({0, 0, 0.0}, {0.25, 0, 0.15}, kT);
  EXPECT_NEAR(s.apex_height_world_m(), 0.25, 1e-12);
  for (int k = 0; k <= 400; ++k) {
    const double t = kT * k / 400.0;
    const double z = s.Evaluate(t).p_world_foot.z();
    EXPECT_GE(z, -1e-12);
    if (t > 0.5 * kT) {
      EXPECT_GE(z, 0.15 - 1e-12) << t;  // descends onto the step from above
    }
  }
}

// v and a of Evaluate against central differences of p and v
void ExpectDerivativesConsistent(const SwingTrajectory& s, double t_begin, double t_end) {
  const double h = 1e-6;
  for (double t = t_begin + 2 * h; t < t_end - 2 * h; t += 0.005) {
    const SwingState m = s.Evaluate(t - h), c = s.Evaluate(t), p = s.Evaluate(t + h);
    ExpectNear((p.p_world_foot - m.p_world_foot) / (2 * h), c.v_world_foot, 1e-6, "velocity");
    ExpectNear((p.v_world_foot - m.v_world_foot) / (2 * h), c.a_world_foot, 2e-4, "acceleration");
  }
}

TEST(SwingTrajectory, VelocityAndAccelerationMatchFiniteDifferences) {
  SwingTrajectory s;
  s.Configure(Config());
  s.Start({0.1, -0.2, 0.02}, {0.3, -0.1, -0.05}, kT);
  ExpectDerivativesConsistent(s, 0.0, kT);
}

// Re-target at t_r in the three regimes (ascent re-planned, apex kept, descent only):
// position, velocity and acceleration are the same just before (old trajectory) and at
// t_r (new one); the new one ends at the new target at rest and is smooth itself.
class SwingRetarget : public ::testing::TestWithParam<double> {};

TEST_P(SwingRetarget, NoJumpsAndNewTargetReached) {
  const double t_r = GetParam();
  SwingTrajectory s;
  s.Configure(Config());
  s.Start({0, 0, 0}, {0.2, 0.0, 0.0}, kT);
  const SwingTrajectory before = s;
  const Eigen::Vector3d target(0.26, 0.05, 0.04);
  ASSERT_EQ(s.Retarget(t_r, target), SwingStatus::kOk);
  const SwingState a = before.Evaluate(t_r), b = s.Evaluate(t_r);
  ExpectNear(a.p_world_foot, b.p_world_foot, 1e-12, "position");
  ExpectNear(a.v_world_foot, b.v_world_foot, 1e-10, "velocity");
  ExpectNear(a.a_world_foot, b.a_world_foot, 1e-8, "acceleration");
  // one-sided differences across t_r: old trajectory before, new after
  const double h = 1e-5;
  const Eigen::Vector3d v_left = (before.Evaluate(t_r).p_world_foot - before.Evaluate(t_r - h).p_world_foot) / h;
  const Eigen::Vector3d v_right = (s.Evaluate(t_r + h).p_world_foot - s.Evaluate(t_r).p_world_foot) / h;
  ExpectNear(v_left, v_right, 1e-3, "finite-difference velocity across t_r");
  const SwingState end = s.Evaluate(kT);
  ExpectNear(end.p_world_foot, target, 1e-12, "new target");
  ExpectNear(end.v_world_foot, Eigen::Vector3d::Zero(), 1e-9, "touch-down velocity");
  ExpectNear(end.a_world_foot, Eigen::Vector3d::Zero(), 1e-7, "touch-down acceleration");
  ExpectDerivativesConsistent(s, t_r, kT);
  // the apex condition (0.10 above the higher end) holds when the ascent was re-planned
  if (t_r < 0.5 * kT - Config().min_ascent_replan_time_s) {
    EXPECT_NEAR(s.Evaluate(0.5 * kT).p_world_foot.z(), 0.14, 1e-12);
  }
}

INSTANTIATE_TEST_SUITE_P(Regimes, SwingRetarget, ::testing::Values(0.05, 0.15, 0.19, 0.2, 0.25, 0.35));

TEST(SwingTrajectory, ContinuousRetargetingAtControlRate) {
  // target drifts 0.25 m/s forward (0.1 m over the swing), updated every 2.5 ms: the
  // foot path stays smooth
  SwingTrajectory s;
  s.Configure(Config());
  Eigen::Vector3d target(0.2, 0, 0);
  s.Start({0, 0, 0}, target, kT);
  const double dt = 0.0025;
  SwingState last = s.Evaluate(0.0);
  double max_acc = 0.0;
  int frozen = 0;
  for (int k = 1; k * dt <= kT + 1e-12; ++k) {
    const double t = k * dt;
    target.x() += 0.25 * dt;
    if (s.Retarget(t, target) == SwingStatus::kFrozen) ++frozen;
    const SwingState now = s.Evaluate(t);
    // velocity steps between ticks are bounded by the acceleration
    EXPECT_LT((now.v_world_foot - last.v_world_foot).norm(), 60.0 * dt) << t;
    max_acc = std::max(max_acc, now.a_world_foot.norm());
    last = now;
  }
  EXPECT_LT(max_acc, 45.0) << max_acc;  // nominal z alone peaks at 27 m/s^2
  EXPECT_GT(max_acc, 1.0) << max_acc;
  EXPECT_GT(frozen, 0);  // the last 30 ms ignore the target
  EXPECT_NEAR(s.Evaluate(kT).p_world_foot.x(), s.p_world_target().x(), 1e-12);
}

TEST(SwingTrajectory, RetargetIsFrozenNearTouchDownAndNeedsStart) {
  SwingTrajectory s;
  s.Configure(Config());
  EXPECT_EQ(s.Retarget(0.1, {0, 0, 0}), SwingStatus::kNotStarted);
  s.Start({0, 0, 0}, {0.2, 0, 0}, kT);
  EXPECT_EQ(s.Retarget(kT - 0.01, {0.3, 0, 0}), SwingStatus::kFrozen);
  EXPECT_NEAR(s.Evaluate(kT).p_world_foot.x(), 0.2, 1e-12);
  EXPECT_EQ(s.Start({0, 0, 0}, {0.2, 0, 0}, 0.0), SwingStatus::kInvalidInput);
  EXPECT_EQ(s.Retarget(0.1, {std::nan(""), 0, 0}), SwingStatus::kInvalidInput);
}

class FixedObstacle : public SwingClearance {
 public:
  double MaxTerrainHeight(const Eigen::Vector2d&, const Eigen::Vector2d&) const override { return height; }
  double height = 0.25;
};

TEST(SwingTrajectory, ClearanceHookRaisesTheApex) {
  SwingTrajectory s;
  s.Configure(Config());
  FixedObstacle obstacle;
  s.Start({0, 0, 0}, {0.2, 0, 0}, kT, &obstacle);
  EXPECT_NEAR(s.apex_height_world_m(), 0.25 + 0.08, 1e-12);
  EXPECT_NEAR(s.Evaluate(0.5 * kT).p_world_foot.z(), 0.33, 1e-12);
  obstacle.height = 0.02;  // low terrain: the normal apex wins
  s.Start({0, 0, 0}, {0.2, 0, 0}, kT, &obstacle);
  EXPECT_NEAR(s.apex_height_world_m(), 0.10, 1e-12);
  obstacle.height = std::nan("");  // unknown terrain is ignored
  s.Start({0, 0, 0}, {0.2, 0, 0}, kT, &obstacle);
  EXPECT_NEAR(s.apex_height_world_m(), 0.10, 1e-12);
  // a step up onto known terrain: the margin over the terrain (which holds the target),
  // not apex_height_m over the target; blind, the apex stays above the target
  obstacle.height = 0.18;
  s.Start({0, 0, 0.03}, {0.26, 0, 0.18}, kT, &obstacle);
  EXPECT_NEAR(s.apex_height_world_m(), 0.18 + 0.08, 1e-12);
  s.Start({0, 0, 0.03}, {0.26, 0, 0.18}, kT, nullptr);
  EXPECT_NEAR(s.apex_height_world_m(), 0.18 + 0.10, 1e-12);
}

TEST(SwingTrajectory, OverAStepUpTheFootLiftsBeforeItMovesForward) {
  SwingTrajectory s;
  s.Configure(Config());  // lift_phase 0.25, terrain_step_m 0.05
  FixedObstacle step;
  step.height = 0.18;  // foot centre over a 15 cm step
  ASSERT_EQ(s.Start({1.35, -0.3, 0.03}, {1.61, -0.3, 0.18}, kT, &step), SwingStatus::kOk);
  const double t_h0 = 0.25 * kT;
  for (int k = 0; k <= 100; ++k) {
    const double t = t_h0 * k / 100.0;
    const SwingState now = s.Evaluate(t);
    EXPECT_DOUBLE_EQ(now.p_world_foot.x(), 1.35) << t;
    EXPECT_DOUBLE_EQ(now.v_world_foot.x(), 0.0) << t;
  }
  EXPECT_GT(s.Evaluate(t_h0).p_world_foot.z(), 0.03 + 0.4 * (0.18 + 0.08 - 0.03)) << "lifted by then";
  // a riser 15 cm ahead of the lift-off: the foot is above the step before it gets there
  for (int k = 0; k <= 400; ++k) {
    const SwingState now = s.Evaluate(kT * k / 400.0);
    if (now.p_world_foot.x() >= 1.47 && now.p_world_foot.x() <= 1.55) {
      EXPECT_GT(now.p_world_foot.z(), 0.20) << now.p_world_foot.transpose();
    }
  }
  // the touch-down is still at rest on the target, and finite differences match
  ExpectNear(s.Evaluate(kT).p_world_foot, Eigen::Vector3d(1.61, -0.3, 0.18), 1e-12, "touch-down");
  for (double t : {0.05, 0.12, 0.2, 0.3}) {
    const double h = 1e-6;
    const Eigen::Vector3d fd = (s.Evaluate(t + h).p_world_foot - s.Evaluate(t - h).p_world_foot) / (2 * h);
    ExpectNear(s.Evaluate(t).v_world_foot, fd, 1e-6, "velocity at " + std::to_string(t));
  }
  // flat ground keeps the plain profile: moving from the first instant
  FixedObstacle flat;
  flat.height = 0.04;
  s.Start({0.0, 0.0, 0.03}, {0.25, 0.0, 0.03}, kT, &flat);
  EXPECT_GT(s.Evaluate(0.05 * kT).p_world_foot.x(), 0.0);
}

TEST(SwingTrajectory, OverAStepDownTheFootIsOverTheTargetBeforeItDescends) {
  SwingTrajectory s;
  s.Configure(Config());  // descend_phase 0.25
  FixedObstacle step;
  step.height = 0.18;  // lift-off on the step, target 15 cm below
  ASSERT_EQ(s.Start({1.40, 0.3, 0.18}, {1.66, 0.3, 0.03}, kT, &step), SwingStatus::kOk);
  EXPECT_DOUBLE_EQ(s.Evaluate(0.01).v_world_foot.x() > 0.0, true) << "no lift phase: lift-off is on top";
  for (int k = 0; k <= 100; ++k) {
    const double t = 0.75 * kT + 0.25 * kT * k / 100.0;
    EXPECT_NEAR(s.Evaluate(t).p_world_foot.x(), 1.66, 1e-12) << t;
  }
  // a re-target in the descent moves only the height
  EXPECT_EQ(s.Retarget(0.8 * kT, {1.70, 0.3, 0.01}, &step), SwingStatus::kOk);
  EXPECT_NEAR(s.Evaluate(kT).p_world_foot.x(), 1.66, 1e-12);
  EXPECT_NEAR(s.Evaluate(kT).p_world_foot.z(), 0.01, 1e-12);
  // before the horizontal motion starts a re-target re-plans the window from rest
  ASSERT_EQ(s.Start({1.35, -0.3, 0.03}, {1.61, -0.3, 0.18}, kT, &step), SwingStatus::kOk);
  EXPECT_EQ(s.Retarget(0.05, {1.63, -0.3, 0.18}, &step), SwingStatus::kOk);
  EXPECT_DOUBLE_EQ(s.Evaluate(0.09).p_world_foot.x(), 1.35);
  EXPECT_NEAR(s.Evaluate(kT).p_world_foot.x(), 1.63, 1e-12);
}

TEST(SwingTrajectory, RealTimePathDoesNotAllocate) {
  if (!stride::testing::kMallocCounterAvailable) GTEST_SKIP() << "malloc owned by the sanitizer";
  SwingTrajectory s;
  s.Configure(Config());
  FixedObstacle obstacle;
  double sum = 0.0;
  std::size_t allocations = 0;
  {
    stride::testing::MallocCounter counter;
    s.Start({0, 0, 0}, {0.2, 0, 0}, kT, &obstacle);
    for (int k = 1; k < 160; ++k) {
      s.Retarget(k * 0.0025, {0.2 + 0.001 * k, 0.0, 0.0}, &obstacle);
      sum += s.Evaluate(k * 0.0025).p_world_foot.z();
    }
    allocations = counter.count();
  }
  EXPECT_EQ(allocations, 0u);
  EXPECT_GT(sum, 0.0);
  static void* (*volatile allocate)(std::size_t) = std::malloc;
  stride::testing::MallocCounter counter;
  void* p = allocate(64);
  EXPECT_GE(counter.count(), 1u);
  std::free(p);
}

TEST(SwingConfig, ShippedFileEqualsDefaultsAndTyposAreErrors) {
  const std::string path = stride::testing::SourcePath("config/swing/swing.yaml");
  const SwingConfig c = LoadSwingConfigFile(path), d;
  EXPECT_EQ(c.apex_height_m, d.apex_height_m);
  EXPECT_EQ(c.apex_phase, d.apex_phase);
  EXPECT_EQ(c.clearance_margin_m, d.clearance_margin_m);
  EXPECT_EQ(c.retarget_freeze_time_s, d.retarget_freeze_time_s);
  EXPECT_EQ(c.min_ascent_replan_time_s, d.min_ascent_replan_time_s);
  std::ifstream f(path);
  std::stringstream ss;
  ss << f.rdbuf();
  std::string text = ss.str();
  text.replace(text.find("apex_phase"), 10, "apex_fase");
  try {
    LoadSwingConfigString(text, "typo.yaml");
    FAIL() << "expected a ConfigError";
  } catch (const config::ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("typo.yaml:"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("apex_fase"), std::string::npos) << e.what();
  }
  EXPECT_THROW(LoadSwingConfigString("swing: {apex_height_m: 0.1, apex_phase: 0.95, "
                                     "clearance_margin_m: 0.0, retarget_freeze_time_s: 0.0, "
                                     "min_ascent_replan_time_s: 0.0, lift_phase: 0.25, descend_phase: 0.25, "
                                     "terrain_step_m: 0.05, extension_speed_mps: 0.4, "
                                     "max_extension_m: 0.1}",
                                     "bad.yaml"),
               config::ConfigError);
}

TEST(SwingTrajectory, ExtensionGoesStraightDownFromTheTargetAndStopsAtItsDepth) {
  SwingConfig config;
  config.extension_speed_mps = 0.5;
  config.max_extension_m = 0.08;
  SwingTrajectory s;
  s.Configure(config);
  const Eigen::Vector3d target(0.3, 0.1, -0.05);
  ASSERT_EQ(s.Start({0.0, 0.1, 0.0}, target, 0.4), SwingStatus::kOk);
  // continuous with the end of the swing
  EXPECT_LT((s.EvaluateExtension(0.0).p_world_foot - s.Evaluate(0.4).p_world_foot).norm(), 1e-12);
  const SwingState mid = s.EvaluateExtension(0.1);
  EXPECT_NEAR(mid.p_world_foot.z(), target.z() - 0.05, 1e-12);
  EXPECT_DOUBLE_EQ(mid.p_world_foot.x(), target.x());
  EXPECT_DOUBLE_EQ(mid.p_world_foot.y(), target.y());
  EXPECT_DOUBLE_EQ(mid.v_world_foot.z(), -0.5);
  // finite difference of the position is the reported velocity
  EXPECT_NEAR((s.EvaluateExtension(0.101).p_world_foot.z() - s.EvaluateExtension(0.099).p_world_foot.z()) / 0.002,
              mid.v_world_foot.z(), 1e-9);
  const SwingState deep = s.EvaluateExtension(1.0);
  EXPECT_NEAR(deep.p_world_foot.z(), target.z() - 0.08, 1e-12);
  EXPECT_EQ(deep.v_world_foot.z(), 0.0);
  config.max_extension_m = 0.5;
  EXPECT_THROW(s.Configure(config), std::invalid_argument);
}

TEST(SwingConfig, DefaultsEqualTheShippedFile) {
  EXPECT_TRUE(LoadSwingConfigFile(stride::testing::SourcePath("config/swing/swing.yaml")) == SwingConfig{});
}

}  // namespace
}  // namespace stride::swing
