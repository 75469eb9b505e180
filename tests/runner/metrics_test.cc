// Stance-slip metric (tools/runner/metrics.h): sliding of the contact point, not the
// rolling of the foot sphere.
#include "tools/runner/metrics.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <array>
#include <cmath>

namespace stride::runner {
namespace {

constexpr double kRadius = 0.03;

Eigen::Matrix3d Rotation(const Eigen::Vector3d& axis, double angle) {
  return Eigen::AngleAxisd(angle, axis.normalized()).toRotationMatrix();
}

// A phase of n samples: the foot turns about `axis` by `angle` in total and its centre
// moves by rolling (r theta x z) plus `sliding`, both linearly in time.
StanceSlipTracker::Sample RunPhase(StanceSlipTracker& tracker, int n, const Eigen::Vector3d& axis,
                                   double angle, const Eigen::Vector2d& sliding, double* max_slip,
                                   double* max_travel, int* phases) {
  const Eigen::Vector3d start(0.4, 0.3, 0.03);
  const Eigen::Matrix3d R0 = Rotation(Eigen::Vector3d(0.2, 1.0, 0.1), 0.3);
  StanceSlipTracker::Sample s;
  for (int k = 0; k < n; ++k) {
    const double a = angle * k / (n - 1);
    const Eigen::Vector3d theta = a * axis.normalized();
    const Eigen::Vector3d rolling = kRadius * theta.cross(Eigen::Vector3d::UnitZ());
    const Eigen::Vector3d slide(sliding.x() * k / (n - 1), sliding.y() * k / (n - 1), 0.0);
    s = tracker.Add(true, start + rolling + slide, Rotation(axis, a) * R0);
    *phases += s.phase_started;
    if (s.scored) {
      *max_slip = std::max(*max_slip, s.slip);
      *max_travel = std::max(*max_travel, s.travel);
    }
  }
  return s;
}

TEST(StanceSlipTracker, PureRollingIsNotSlip) {
  // 0.7 rad of shank pitch and roll in one stance phase: the centre travels ~2 cm
  const std::array<Eigen::Vector3d, 3> axes = {Eigen::Vector3d::UnitY(), Eigen::Vector3d::UnitX(),
                                               Eigen::Vector3d(1.0, -1.0, 0.3)};
  for (const Eigen::Vector3d& axis : axes) {
    StanceSlipTracker tracker(kRadius);
    double slip = 0.0, travel = 0.0;
    int phases = 0;
    RunPhase(tracker, 220, axis, 0.7, Eigen::Vector2d::Zero(), &slip, &travel, &phases);
    EXPECT_EQ(phases, 1);
    EXPECT_LT(slip, 1e-4) << axis.transpose();
    // travel from the 4th sample on: 216/219 of the rolling in the horizontal plane
    const Eigen::Vector3d a = axis.normalized();
    const double horizontal = std::hypot(a.x(), a.y());
    EXPECT_NEAR(travel, kRadius * 0.7 * horizontal * 216.0 / 219.0, 1e-4) << axis.transpose();
  }
}

TEST(StanceSlipTracker, SlidingWithoutTurningIsSlip) {
  StanceSlipTracker tracker(kRadius);
  double slip = 0.0, travel = 0.0;
  int phases = 0;
  RunPhase(tracker, 220, Eigen::Vector3d::UnitY(), 0.0, Eigen::Vector2d(0.03, -0.04), &slip,
           &travel, &phases);
  EXPECT_NEAR(slip, 0.05 * 216.0 / 219.0, 1e-9);
  EXPECT_NEAR(travel, slip, 1e-12);
}

TEST(StanceSlipTracker, SlidingWhileRollingCountsOnlyTheSliding) {
  StanceSlipTracker tracker(kRadius);
  double slip = 0.0, travel = 0.0;
  int phases = 0;
  RunPhase(tracker, 220, Eigen::Vector3d::UnitY(), 0.7, Eigen::Vector2d(0.0, 0.01), &slip, &travel,
           &phases);
  EXPECT_NEAR(slip, 0.01 * 216.0 / 219.0, 1e-4);
  EXPECT_GT(travel, 0.02);
}

TEST(StanceSlipTracker, ReferenceAfterTouchDownAndResetOnLiftOff) {
  StanceSlipTracker tracker(kRadius);
  const Eigen::Matrix3d I = Eigen::Matrix3d::Identity();
  // touch-down impact in the first three samples is not scored
  EXPECT_FALSE(tracker.Add(true, {0.0, 0.0, 0.03}, I).scored);
  EXPECT_FALSE(tracker.Add(true, {0.005, 0.0, 0.03}, I).scored);
  EXPECT_FALSE(tracker.Add(true, {0.010, 0.0, 0.03}, I).scored);
  const auto reference = tracker.Add(true, {0.010, 0.0, 0.03}, I);
  EXPECT_TRUE(reference.phase_started);
  EXPECT_FALSE(reference.scored);
  const auto after = tracker.Add(true, {0.013, 0.0, 0.03}, I);
  EXPECT_TRUE(after.scored);
  EXPECT_FALSE(after.phase_started);
  EXPECT_NEAR(after.slip, 0.003, 1e-12);
  // lift-off ends the phase; the next one has its own reference
  EXPECT_FALSE(tracker.Add(false, {0.2, 0.0, 0.1}, I).scored);
  for (int k = 0; k < 3; ++k) EXPECT_FALSE(tracker.Add(true, {0.3, 0.0, 0.03}, I).scored);
  EXPECT_TRUE(tracker.Add(true, {0.3, 0.0, 0.03}, I).phase_started);
  EXPECT_NEAR(tracker.Add(true, {0.3, 0.001, 0.03}, I).slip, 0.001, 1e-12);
}

}  // namespace
}  // namespace stride::runner
