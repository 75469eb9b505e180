#include "app/safety_layer.h"

#include <gtest/gtest.h>

#include <cmath>

namespace stride::app {
namespace {

hal::JointCommand Pd() {
  hal::JointCommand c;
  c.mode.fill(hal::DriveMode::kPdTorque);
  c.kp.fill(100.0);
  c.kd.fill(2.0);
  return c;
}

void ExpectDamping(const hal::JointCommand& c, double kd) {
  for (int j = 0; j < hal::kNumJoints; ++j) {
    EXPECT_EQ(c.mode[j], hal::DriveMode::kDamping);
    EXPECT_DOUBLE_EQ(c.kd[j], kd);
    EXPECT_DOUBLE_EQ(c.tau_ff[j], 0.0);
  }
}

TEST(SafetyLayer, PassesAGoodCommandAndClampsLimits) {
  const SafetyConfig config;
  SafetyLayer safety(config);
  hal::RobotState state;
  auto c = Pd();
  c.tau_ff[3] = 200.0;
  c.q_des[0] = 1.5;   // beyond the HAA soft limit
  c.q_des[1] = 0.3;
  safety.Filter(state, 0.0, 0.0, c);
  EXPECT_FALSE(safety.latched());
  EXPECT_EQ(c.mode[0], hal::DriveMode::kPdTorque);
  EXPECT_DOUBLE_EQ(c.tau_ff[3], config.torque_limit);
  EXPECT_DOUBLE_EQ(c.q_des[0], config.haa_limits[1]);
  EXPECT_DOUBLE_EQ(c.q_des[1], 0.3);
  EXPECT_EQ(safety.counters().torque_clamps, 1u);
  EXPECT_EQ(safety.counters().position_clamps, 1u);
}

TEST(SafetyLayer, NanInStateLatchesDampingForGood) {
  const SafetyConfig config;
  SafetyLayer safety(config);
  hal::RobotState state;
  state.qd[5] = NAN;
  auto c = Pd();
  safety.Filter(state, 0.0, 0.0, c);
  EXPECT_TRUE(safety.latched());
  EXPECT_EQ(safety.reason(), SafetyReason::kNonFiniteState);
  ExpectDamping(c, config.kd_damping);
  // a good state later does not unlatch
  state.qd[5] = 0.0;
  c = Pd();
  safety.Filter(state, 0.0, 0.0, c);
  EXPECT_TRUE(safety.latched());
  ExpectDamping(c, config.kd_damping);
}

TEST(SafetyLayer, NanInCommandLatches) {
  SafetyLayer safety(SafetyConfig{});
  auto c = Pd();
  c.tau_ff[2] = NAN;
  safety.Filter(hal::RobotState{}, 0.0, 0.0, c);
  EXPECT_EQ(safety.reason(), SafetyReason::kNonFiniteCommand);
  ExpectDamping(c, SafetyConfig{}.kd_damping);
}

TEST(SafetyLayer, TiltBeyondLimitLatches) {
  SafetyConfig config;
  config.max_tilt_rad = 0.5;
  SafetyLayer safety(config);
  auto c = Pd();
  safety.Filter(hal::RobotState{}, 0.49, -0.49, c);
  EXPECT_FALSE(safety.latched());
  safety.Filter(hal::RobotState{}, 0.0, 0.51, c);
  EXPECT_EQ(safety.reason(), SafetyReason::kTilt);
}

TEST(SafetyLayer, MeasuredJointBeyondLimitLatches) {
  const SafetyConfig config;
  SafetyLayer safety(config);
  hal::RobotState state;
  state.q[2] = config.kfe_limits[0] - config.joint_limit_margin - 0.01;
  auto c = Pd();
  safety.Filter(state, 0, 0, c);
  EXPECT_EQ(safety.reason(), SafetyReason::kJointLimit);
}

TEST(SafetyLayer, StaleStateTripKeepsTheFirstReasonAndCountsAll) {
  SafetyLayer safety(SafetyConfig{});
  safety.Trip(SafetyReason::kStaleState);
  safety.Trip(SafetyReason::kTilt);
  EXPECT_EQ(safety.reason(), SafetyReason::kStaleState);
  EXPECT_EQ(safety.counters().trips, 2u);
}

}  // namespace
}  // namespace stride::app
