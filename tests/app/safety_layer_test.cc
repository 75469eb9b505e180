#include "app/safety_layer.h"

#include <gtest/gtest.h>

#include <cmath>
#include <set>
#include <string>

#include "test_support/malloc_counter.h"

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
  c.q_des[0] = 1.5;  // beyond the HAA soft limit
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

// the torque the drive produces for joint j at the measured state
double DriveTorque(const hal::JointCommand& c, const hal::RobotState& s, int j) {
  return c.tau_ff[j] + c.kp[j] * (c.q_des[j] - s.q[j]) + c.kd[j] * (c.qd_des[j] - s.qd[j]);
}

TEST(SafetyLayer, CommandedJointVelocityIsClampedAndCounted) {
  const SafetyConfig config;
  SafetyLayer safety(config);
  auto c = Pd();
  c.kp.fill(0.0);  // no PD torque bound in the way
  c.kd.fill(0.0);
  c.qd_des[4] = 20.0;
  c.qd_des[5] = -19.0;
  c.qd_des[6] = 3.0;
  safety.Filter(hal::RobotState{}, 0, 0, c);
  EXPECT_FALSE(safety.latched());
  EXPECT_DOUBLE_EQ(c.qd_des[4], config.joint_velocity_limits[1]);
  EXPECT_DOUBLE_EQ(c.qd_des[5], -config.joint_velocity_limits[2]);
  EXPECT_DOUBLE_EQ(c.qd_des[6], 3.0);
  EXPECT_EQ(safety.counters().velocity_clamps, 2u);
}

TEST(SafetyLayer, MeasuredJointVelocityBeyondLimitAndMarginLatches) {
  const SafetyConfig config;
  const double latch = config.joint_velocity_limits[2] + config.joint_velocity_margin;
  SafetyLayer safety(config);
  hal::RobotState state;
  state.qd[8] = -(latch - 0.01);  // beyond the limit, within the margin: the drive's business
  auto c = Pd();
  safety.Filter(state, 0, 0, c);
  EXPECT_FALSE(safety.latched());
  state.qd[8] = -(latch + 0.01);
  c = Pd();
  safety.Filter(state, 0, 0, c);
  EXPECT_EQ(safety.reason(), SafetyReason::kJointVelocity);
  EXPECT_EQ(safety.counters().trips_by_reason[static_cast<int>(SafetyReason::kJointVelocity)], 1u);
  ExpectDamping(c, config.kd_damping);
}

// tau_ff + kp (q* - q) + kd (qd* - qd) at the measured state stays within the torque
// limit: q*, qd* move towards q, qd by one factor; tau_ff and the gains stay
TEST(SafetyLayer, PdTorqueIsBoundedByPullingTheTargetsIn) {
  const SafetyConfig config;
  SafetyLayer safety(config);
  hal::RobotState state;
  state.q[1] = 0.1;
  state.qd[1] = 1.0;
  state.q[2] = -0.5;
  auto c = Pd();  // kp 100, kd 2
  c.tau_ff[1] = 60.0;
  c.q_des[1] = 0.6;   // kp e = 50
  c.qd_des[1] = 0.0;  // kd e = -2: total 108
  c.tau_ff[2] = -70.0;
  c.q_des[2] = -0.8;  // kp e = -30: total -100
  c.tau_ff[4] = 75.0;
  c.q_des[4] = 0.04;  // total 79: untouched
  safety.Filter(state, 0, 0, c);
  EXPECT_FALSE(safety.latched());
  EXPECT_NEAR(DriveTorque(c, state, 1), config.torque_limit, 1e-9);
  EXPECT_NEAR(DriveTorque(c, state, 2), -config.torque_limit, 1e-9);
  EXPECT_NEAR(DriveTorque(c, state, 4), 79.0, 1e-9);
  const double s = (80.0 - 60.0) / 48.0;
  EXPECT_NEAR(c.q_des[1], 0.1 + s * 0.5, 1e-12);
  EXPECT_NEAR(c.qd_des[1], 1.0 - s * 1.0, 1e-12);
  EXPECT_DOUBLE_EQ(c.tau_ff[1], 60.0);
  EXPECT_DOUBLE_EQ(c.kp[1], 100.0);
  EXPECT_NEAR(c.q_des[2], -0.5 - (10.0 / 30.0) * 0.3, 1e-12);
  EXPECT_EQ(safety.counters().pd_torque_scalings, 2u);
  // with tau_ff clamped first, every joint's drive torque is within the limit
  c = Pd();
  for (int j = 0; j < hal::kNumJoints; ++j) {
    c.tau_ff[j] = (j % 2 ? 1 : -1) * 300.0;
    c.q_des[j] = (j % 2 ? 1 : -1) * 2.0;
    c.qd_des[j] = (j % 2 ? 1 : -1) * 5.0;
  }
  hal::RobotState moving;
  moving.qd.fill(-3.0);
  safety.Filter(moving, 0, 0, c);
  for (int j = 0; j < hal::kNumJoints; ++j) {
    EXPECT_LE(std::abs(DriveTorque(c, moving, j)), config.torque_limit + 1e-9) << j;
  }
}

TEST(SafetyLayer, GainsAreClampedToTheirRangeAndCounted) {
  const SafetyConfig config;
  SafetyLayer safety(config);
  auto c = Pd();
  c.kp[0] = -5.0;
  c.kp[1] = 1e4;
  c.kd[2] = 100.0;
  c.kd[3] = -0.1;
  safety.Filter(hal::RobotState{}, 0, 0, c);
  EXPECT_FALSE(safety.latched());
  EXPECT_DOUBLE_EQ(c.kp[0], 0.0);
  EXPECT_DOUBLE_EQ(c.kp[1], config.max_kp);
  EXPECT_DOUBLE_EQ(c.kd[2], config.max_kd);
  EXPECT_DOUBLE_EQ(c.kd[3], 0.0);
  EXPECT_DOUBLE_EQ(c.kp[4], 100.0);
  EXPECT_EQ(safety.counters().gain_clamps, 4u);
}

TEST(SafetyLayer, ImuQuaternionOffUnitLatches) {
  const SafetyConfig config;
  SafetyLayer safety(config);
  hal::RobotState state;
  state.imu.quat_world_imu = {0.0, 0.0, 0.0, 1.0 + 0.5 * config.imu_quat_norm_tolerance};
  auto c = Pd();
  safety.Filter(state, 0, 0, c);
  EXPECT_FALSE(safety.latched());
  state.imu.quat_world_imu = {0.0, 0.0, 0.0, 1.0 - 2.0 * config.imu_quat_norm_tolerance};
  safety.Filter(state, 0, 0, c);
  EXPECT_EQ(safety.reason(), SafetyReason::kImuAttitude);
  EXPECT_STREQ(ToString(safety.reason()), "imu_attitude");
  EXPECT_FALSE(IsRecoverable(safety.reason()));
}

// an IMU without an attitude output (sim sensors `attitude: none`) reports zeros: no fault
TEST(SafetyLayer, ImuWithoutAttitudeOutputDoesNotLatch) {
  const SafetyConfig config;
  SafetyLayer safety(config);
  hal::RobotState state;
  state.imu.quat_world_imu = {0.0, 0.0, 0.0, 0.0};
  auto c = Pd();
  safety.Filter(state, 0, 0, c);
  EXPECT_FALSE(safety.latched());
  state.imu.quat_world_imu = {0.0, 0.0, 0.0, 1e-3};  // almost zero is a broken quaternion
  safety.Filter(state, 0, 0, c);
  EXPECT_EQ(safety.reason(), SafetyReason::kImuAttitude);
}

TEST(SafetyLayer, GyroRateBeyondTheMaximumLatches) {
  const SafetyConfig config;
  SafetyLayer safety(config);
  hal::RobotState state;
  state.imu.gyro_imu = {0.0, -0.99 * config.max_gyro_rate, 0.0};
  auto c = Pd();
  safety.Filter(state, 0, 0, c);
  EXPECT_FALSE(safety.latched());
  state.imu.gyro_imu = {0.0, 0.0, 1.01 * config.max_gyro_rate};
  safety.Filter(state, 0, 0, c);
  EXPECT_EQ(safety.reason(), SafetyReason::kImuGyroRate);
  EXPECT_STREQ(ToString(safety.reason()), "imu_gyro_rate");
}

TEST(SafetyLayer, EveryReasonHasItsOwnName) {
  std::set<std::string> names;
  for (int r = 0; r < kNumSafetyReasons; ++r) names.insert(ToString(static_cast<SafetyReason>(r)));
  EXPECT_EQ(names.size(), static_cast<size_t>(kNumSafetyReasons));
  EXPECT_EQ(names.count("unknown"), 0u);
}

TEST(SafetyLayer, RecoverableReasonsAndTheSaneStateCheck) {
  EXPECT_TRUE(IsRecoverable(SafetyReason::kStateGap));
  EXPECT_TRUE(IsRecoverable(SafetyReason::kDrivesDamped));
  EXPECT_TRUE(IsRecoverable(SafetyReason::kBaseCollapse));
  EXPECT_TRUE(IsRecoverable(SafetyReason::kPlanAge));
  EXPECT_FALSE(IsRecoverable(SafetyReason::kNonFiniteCommand));
  EXPECT_FALSE(IsRecoverable(SafetyReason::kNonFiniteState));
  EXPECT_FALSE(IsRecoverable(SafetyReason::kNoEstimate));
  EXPECT_FALSE(IsRecoverable(SafetyReason::kNone));
  const SafetyConfig config;
  const RecoveryConfig recovery;
  SafetyLayer safety(config);
  hal::RobotState state;
  EXPECT_EQ(safety.RecoveryBlocker(state, 0, 0, recovery), nullptr);
  EXPECT_NE(safety.RecoveryBlocker(state, 0, recovery.max_tilt_rad + 0.01, recovery), nullptr);
  state.q[0] = config.haa_limits[1] + 0.01;
  EXPECT_NE(safety.RecoveryBlocker(state, 0, 0, recovery), nullptr);
  state.q[0] = 0.0;
  state.qd[3] = recovery.max_joint_velocity + 0.01;
  EXPECT_NE(safety.RecoveryBlocker(state, 0, 0, recovery), nullptr);
  state.qd[3] = 0.0;
  state.drive_status[7] = hal::DriveStatus::kWatchdogDamping;
  EXPECT_NE(safety.RecoveryBlocker(state, 0, 0, recovery), nullptr);
  state.drive_status[7] = hal::DriveStatus::kTorqueLimited;  // answering
  EXPECT_EQ(safety.RecoveryBlocker(state, 0, 0, recovery), nullptr);
  state.imu.gyro_imu[0] = NAN;
  EXPECT_NE(safety.RecoveryBlocker(state, 0, 0, recovery), nullptr);
  // an accepted recovery ends the latch and is counted
  safety.Trip(SafetyReason::kStateGap);
  safety.Unlatch();
  EXPECT_FALSE(safety.latched());
  EXPECT_EQ(safety.counters().recoveries, 1u);
  EXPECT_EQ(safety.counters().trips, 1u);
}

// the new Filter paths (every clamp, the PD bound, the IMU and speed checks) allocate nothing
TEST(SafetyLayer, FilterDoesNotAllocate) {
  if (!testing::kMallocCounterAvailable) GTEST_SKIP() << "malloc is owned by the sanitizer";
  SafetyLayer safety(SafetyConfig{});
  hal::RobotState state;
  state.qd.fill(1.0);
  std::size_t allocations = 0;
  {
    testing::MallocCounter counter;
    for (int i = 0; i < 100; ++i) {
      auto c = Pd();
      c.q_des.fill(3.5);
      c.qd_des.fill(-30.0);
      c.tau_ff.fill(150.0);
      c.kp[0] = 1e5;
      c.kd[1] = -1.0;
      safety.Filter(state, 0.1, 0.1, c);
    }
    state.qd[0] = 50.0;  // latches: the damping path
    auto c = Pd();
    safety.Filter(state, 0.1, 0.1, c);
    allocations = counter.count();
  }
  EXPECT_EQ(allocations, 0u);
  EXPECT_EQ(safety.reason(), SafetyReason::kJointVelocity);
  EXPECT_GT(safety.counters().pd_torque_scalings, 0u);
}

}  // namespace
}  // namespace stride::app
