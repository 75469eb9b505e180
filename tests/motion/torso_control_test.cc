// Torso orientation control (thesis Sec 4.1) against hand-computed cases.
#include <gtest/gtest.h>

#include <cmath>

#include "config/strict_yaml.h"
#include "motion/torso_control.h"
#include "motion_solver_checks.h"
#include "motion_test_util.h"

namespace stride::motion {
namespace {

// nominal stance: LF, RF at x = +0.36, LH, RH at x = -0.36, y = +-0.2
std::array<Eigen::Vector3d, 4> Feet(double z_front, double z_hind) {
  return {Eigen::Vector3d(0.36, 0.2, z_front), Eigen::Vector3d(0.36, -0.2, z_front),
          Eigen::Vector3d(-0.36, 0.2, z_hind), Eigen::Vector3d(-0.36, -0.2, z_hind)};
}

TorsoControlConfig Config(double lambda = 0.5, double T = 0.25) {
  TorsoControlConfig c;
  c.pitch_scale = lambda;
  c.time_constant = T;
  return c;
}

TEST(FitPlane, RecoversAPlaneThroughTheFeet) {
  std::array<Eigen::Vector3d, 4> p = Feet(0, 0);
  for (auto& f : p) f.z() = 0.2 * f.x() - 0.1 * f.y() + 0.3;
  const PlaneParameters pi = FitPlane(p);
  EXPECT_NEAR(pi.a, 0.2, 1e-12);
  EXPECT_NEAR(pi.b, -0.1, 1e-12);
  EXPECT_NEAR(pi.d, 0.3, 1e-12);
}

TEST(FitPlane, LeastSquaresOfNonCoplanarFeet) {
  // one foot 4 cm high: symmetric layout -> a = b = 0.04 / (4 * 0.36), d = 0.01 ...
  std::array<Eigen::Vector3d, 4> p = Feet(0, 0);
  p[0].z() = 0.04;  // LF
  const PlaneParameters pi = FitPlane(p);
  // F' F is diagonal for this layout: a = sum x z / sum x^2, b = sum y z / sum y^2, d = mean z
  EXPECT_NEAR(pi.a, 0.36 * 0.04 / (4 * 0.36 * 0.36), 1e-12);
  EXPECT_NEAR(pi.b, 0.2 * 0.04 / (4 * 0.2 * 0.2), 1e-12);
  EXPECT_NEAR(pi.d, 0.01, 1e-12);
}

TEST(TorsoController, FlatGroundGivesZeroPitchAndRoll) {
  TorsoController tc;
  tc.Configure(Config());
  TorsoInputs in;
  in.p_stance = Feet(0.1, 0.1);
  in.p_target = Feet(0.1, 0.1);
  in.swing_phase = {0.7, 0.0, 0.0, 0.7};
  in.heading = 0.4;
  tc.Update(in, 0.0025);
  EXPECT_NEAR(tc.pitch(), 0.0, 1e-14);
  EXPECT_EQ(tc.roll(), 0.0);
  EXPECT_DOUBLE_EQ(tc.yaw(), 0.4);
  EXPECT_NEAR(tc.filtered_plane().d, 0.1, 1e-12);
}

TEST(TorsoController, StepAheadPitchFollowsTheStepScaledByLambda) {
  // front legs swing onto a 0.2 m step: at the end of swing (alpha = 1) the adapted plane
  // rises 0.2 m over the 0.72 m between hind and front feet
  for (const double lambda : {0.0, 0.25, 0.5}) {
    TorsoController tc;
    tc.Configure(Config(lambda));
    TorsoInputs in;
    in.p_stance = Feet(0.0, 0.0);
    in.p_target = Feet(0.2, 0.0);
    in.swing_phase = {1.0, 1.0, 0.0, 0.0};
    tc.Update(in, 0.0);  // first update initialises the filter at the adapted plane
    EXPECT_NEAR(tc.adapted_plane().a, 0.2 / 0.72, 1e-12);
    EXPECT_NEAR(tc.adapted_plane().b, 0.0, 1e-12);
    EXPECT_NEAR(tc.stance_plane().a, 0.0, 1e-12);                               // the stance plane is still flat
    EXPECT_NEAR(tc.pitch(), -std::atan(lambda * 0.2 / 0.72), 1e-12) << lambda;  // nose up
    // half-way through swing the heights are blended half-way
    TorsoController half;
    half.Configure(Config(lambda));
    in.swing_phase = {0.5, 0.5, 0.0, 0.0};
    half.Update(in, 0.0);
    EXPECT_NEAR(half.pitch(), -std::atan(lambda * 0.1 / 0.72), 1e-12);
  }
}

TEST(TorsoController, SlopeAcrossTheHeadingIsDiscardedAsRoll) {
  TorsoController tc;
  tc.Configure(Config());
  TorsoInputs in;
  in.p_stance = Feet(0, 0);
  for (auto& f : in.p_stance) f.z() = 0.5 * f.y();  // left side higher
  in.p_target = in.p_stance;
  tc.Update(in, 0.0);
  EXPECT_NEAR(tc.pitch(), 0.0, 1e-12);  // heading along x: no slope ahead
  EXPECT_EQ(tc.roll(), 0.0);
  // heading along +y: the same slope is now ahead (uphill)
  in.heading = M_PI / 2;
  tc.Update(in, 0.0);
  EXPECT_NEAR(tc.pitch(), -std::atan(0.5 * 0.5), 1e-12);
}

TEST(TorsoController, FirstOrderFilterReachesSixtyThreePercentAfterOneTimeConstant) {
  const double T = 0.25, dt = 0.0025;  // 400 Hz
  TorsoController tc;
  tc.Configure(Config(0.5, T));
  tc.Reset(PlaneParameters{});  // flat
  TorsoInputs in;
  in.p_stance = Feet(0.2, 0.0);  // sudden 0.2 m step in the stance plane
  in.p_target = in.p_stance;
  const double a_target = 0.2 / 0.72;
  const int steps = static_cast<int>(std::lround(T / dt));
  tc.Update(in, dt);
  EXPECT_NEAR(tc.filtered_plane().a, a_target * (1 - std::exp(-dt / T)), 1e-12);  // no jump
  for (int i = 1; i < steps; ++i) tc.Update(in, dt);
  EXPECT_NEAR(tc.filtered_plane().a, a_target * (1 - std::exp(-1.0)), 1e-12);
  EXPECT_NEAR(tc.filtered_plane().d, 0.1 * (1 - std::exp(-1.0)), 1e-12);
  // the exact discretisation does not depend on the tick: one step of T gives the same
  TorsoController coarse;
  coarse.Configure(Config(0.5, T));
  coarse.Reset(PlaneParameters{});
  coarse.Update(in, T);
  EXPECT_NEAR(coarse.filtered_plane().a, tc.filtered_plane().a, 1e-12);
  for (int i = 0; i < 4 * steps; ++i) tc.Update(in, dt);  // 5 T in total
  EXPECT_NEAR(tc.filtered_plane().a, a_target * (1 - std::exp(-5.0)), 1e-12);
  EXPECT_NEAR(tc.pitch(), -std::atan(0.5 * a_target * (1 - std::exp(-5.0))), 1e-12);
}

TEST(TorsoController, PathRegularizerFeedsTheMotionOptimizer) {
  TorsoController tc;
  TorsoControlConfig c = Config(0.5);
  c.nominal_height = 0.5;
  c.knot_spacing = 0.1;
  tc.Configure(c);
  TorsoInputs in;
  in.p_stance = Feet(0.0, 0.0);
  for (auto& f : in.p_stance) f.z() = 0.1 * f.x() + 0.05;  // gentle uphill along x
  in.p_target = in.p_stance;
  tc.Update(in, 0.0);
  PathRegularizer path;
  tc.MakePathRegularizer(Eigen::Vector2d(0.0, 0.0), Eigen::Vector2d(0.3, 0.0), 0.0, 0.9, &path);
  ASSERT_EQ(path.knots.size(), 10u);
  Vector6d pose, vel;
  path.Evaluate(0.5, &pose, &vel);
  EXPECT_NEAR(pose[0], 0.15, 1e-12);
  EXPECT_NEAR(pose[2], 0.1 * 0.15 + 0.05 + 0.5, 1e-12);  // follows the plane
  EXPECT_NEAR(pose[4], -std::atan(0.5 * 0.1), 1e-12);
  EXPECT_EQ(pose[5], 0.0);
  EXPECT_NEAR(vel[2], 0.1 * 0.3, 1e-12);
  // turning: yaw grows with the yaw rate, the CoM moves on the arc
  tc.MakePathRegularizer(Eigen::Vector2d(0.0, 0.0), Eigen::Vector2d(0.3, 0.0), 0.5, 1.0, &path);
  path.Evaluate(1.0, &pose, &vel);
  EXPECT_NEAR(pose[3], 0.5, 1e-12);
  EXPECT_NEAR(pose[0], 0.3 * std::sin(0.5) / 0.5, 1e-12);
  EXPECT_NEAR(pose[1], 0.3 * (1 - std::cos(0.5)) / 0.5, 1e-12);
  EXPECT_NEAR(vel[1], 0.3 * std::sin(0.5), 1e-12);
}

TEST(TorsoControlConfig, LoadsShippedDefaultAndRejectsBadLambda) {
  const TorsoControlConfig c = LoadTorsoControlConfig(testing::SourcePath("config/motion/torso_control.yaml"));
  EXPECT_GE(c.pitch_scale, 0.0);
  EXPECT_LE(c.pitch_scale, 0.5);
  TorsoControlConfig bad;
  bad.pitch_scale = 0.7;
  EXPECT_THROW(Validate(bad), std::invalid_argument);
  bad = TorsoControlConfig{};
  bad.time_constant = 0.0;
  EXPECT_THROW(Validate(bad), std::invalid_argument);
}

TEST(TorsoControlConfig, DefaultsEqualTheShippedFile) {
  EXPECT_TRUE(LoadTorsoControlConfig(testing::SourcePath("config/motion/torso_control.yaml")) == TorsoControlConfig{});
}

}  // namespace
}  // namespace stride::motion

namespace stride::motion {
namespace {

// The regularizer of the torso controller drives the motion optimizer: on a step ahead
// the optimised pitch follows the scaled terrain pitch, and SQP and Ipopt agree.
TEST(TorsoController, RegularizerFeedsTheSqpAndIpoptAlike) {
  TorsoController tc;
  tc.Configure(LoadTorsoControlConfig(testing::SourcePath("config/motion/torso_control.yaml")));
  TorsoInputs in;
  in.p_stance = Feet(0.0, 0.0);
  in.p_target = Feet(0.1, 0.0);  // front feet swinging onto a 0.1 m step
  in.swing_phase = {1.0, 1.0, 0.0, 0.0};
  tc.Update(in, 0.0);
  ASSERT_LT(tc.pitch(), -0.01);

  const MotionConfig cfg = testing::DefaultConfig();
  const gait::ContactSchedule s = gait::BuildContactSchedule(testing::Gait("trot"));
  MotionInputs mi = MakeSyntheticInputs(s, SyntheticOptions{});
  tc.MakePathRegularizer(Eigen::Vector2d::Zero(), mi.v_ref, mi.yaw_rate_ref, s.horizon, &mi.path);
  Vector6d pose0, vel0;
  mi.path.Evaluate(0.0, &pose0, &vel0);
  mi.zeta_init = pose0;
  mi.zeta_dot_init = vel0;
  MotionProblem p;
  p.Setup(cfg, mi);
  const testing::Compared c = testing::SolveBoth(p, cfg);
  testing::ExpectSqpMatchesIpopt(c, "torso regularizer");
  MotionPlan plan;
  p.ExtractPlan(c.sqp.x, &plan);
  double mean_pitch = 0.0;
  const int n = 20;
  for (int i = 0; i < n; ++i) {
    Vector6d pos;
    plan.Evaluate(s.horizon * (i + 0.5) / n, &pos, nullptr, nullptr);
    mean_pitch += pos[4] / n;
  }
  EXPECT_NEAR(mean_pitch, tc.pitch(), 0.25 * std::abs(tc.pitch())) << "regularizer " << tc.pitch();
}

}  // namespace
}  // namespace stride::motion
