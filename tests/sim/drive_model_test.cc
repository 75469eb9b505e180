#include "sim/drive_model.h"

#include <gtest/gtest.h>

#include <cmath>

namespace stride::sim {
namespace {

hal::JointCommand PdCommand(double q_des, double qd_des, double tau_ff, double kp, double kd) {
  hal::JointCommand c;
  c.mode.fill(hal::DriveMode::kPdTorque);
  c.q_des.fill(q_des);
  c.qd_des.fill(qd_des);
  c.tau_ff.fill(tau_ff);
  c.kp.fill(kp);
  c.kd.fill(kd);
  return c;
}

TEST(DriveModel, PdLawWithFeedForward) {
  const DriveParams p;
  const auto out = ComputeDriveTorque(p, PdCommand(0.5, 0.1, 3.0, 100.0, 2.0), 4, 0.4, -0.2, 0.0);
  EXPECT_NEAR(out.tau, 3.0 + 100.0 * 0.1 + 2.0 * 0.3, 1e-12);
  EXPECT_EQ(out.status, hal::DriveStatus::kOk);
}

TEST(DriveModel, TorqueIsClippedToTheLimit) {
  const DriveParams p;
  const auto out = ComputeDriveTorque(p, PdCommand(2.0, 0, 0, 500.0, 0), 0, 0.0, 0.0, 0.0);
  EXPECT_DOUBLE_EQ(out.tau, 80.0);
  EXPECT_EQ(out.status, hal::DriveStatus::kTorqueLimited);
}

TEST(DriveModel, TorqueFadesNearTheSpeedLimitOnlyInTheDirectionOfMotion) {
  const DriveParams p;
  const auto c = PdCommand(0, 0, 50.0, 0, 0);
  EXPECT_DOUBLE_EQ(ComputeDriveTorque(p, c, 0, 0, 0.5 * p.speed_limit, 0).tau, 50.0);
  EXPECT_NEAR(ComputeDriveTorque(p, c, 0, 0, 0.9 * p.speed_limit, 0).tau, 40.0, 1e-9);
  EXPECT_DOUBLE_EQ(ComputeDriveTorque(p, c, 0, 0, 1.1 * p.speed_limit, 0).tau, 0.0);
  EXPECT_DOUBLE_EQ(ComputeDriveTorque(p, c, 0, 0, -1.1 * p.speed_limit, 0).tau, 50.0);  // braking
}

TEST(DriveModel, StaleCommandFallsBackToDamping) {
  DriveParams p;
  p.watchdog_timeout_s = 0.01;
  const auto c = PdCommand(0.2, 0, 10.0, 100.0, 1.0);
  const auto fresh = ComputeDriveTorque(p, c, 2, 0.0, 0.5, 0.009);
  EXPECT_EQ(fresh.status, hal::DriveStatus::kOk);
  const auto stale = ComputeDriveTorque(p, c, 2, 0.0, 0.5, 0.011);
  EXPECT_EQ(stale.status, hal::DriveStatus::kWatchdogDamping);
  EXPECT_DOUBLE_EQ(stale.tau, -p.kd_damping * 0.5);
}

TEST(DriveModel, NonFiniteCommandNeverReachesTheMotor) {
  const DriveParams p;
  const auto out = ComputeDriveTorque(p, PdCommand(NAN, 0, 0, 100.0, 0), 0, 0.0, 1.0, 0.0);
  EXPECT_TRUE(std::isfinite(out.tau));
  EXPECT_DOUBLE_EQ(out.tau, -p.kd_damping * 1.0);
}

TEST(DriveModel, DisabledGivesZeroTorque) {
  hal::JointCommand c;
  c.mode.fill(hal::DriveMode::kDisabled);
  EXPECT_DOUBLE_EQ(ComputeDriveTorque(DriveParams{}, c, 0, 1.0, 1.0, 0.0).tau, 0.0);
}

// the mode byte crosses shared memory: any value can arrive, and an unknown one must not
// mean zero torque with status ok (a limp robot that reports nothing)
TEST(DriveModel, UnknownModeIsRejectedWithDampingAndAFaultStatus) {
  const DriveParams p;
  hal::JointCommand c = PdCommand(0.5, 0, 10.0, 100.0, 1.0);
  for (const int byte : {3, 7, 128, 255}) {
    c.mode[4] = static_cast<hal::DriveMode>(byte);
    const auto out = ComputeDriveTorque(p, c, 4, 0.0, 0.8, 0.0);
    EXPECT_DOUBLE_EQ(out.tau, -p.kd_damping * 0.8) << byte;
    EXPECT_EQ(out.status, hal::DriveStatus::kCommandRejected) << byte;
    // the other joints follow their own (valid) commands
    EXPECT_EQ(ComputeDriveTorque(p, c, 3, 0.5, 0.0, 0.0).status, hal::DriveStatus::kOk);
  }
  // a stale command is watchdog damping whatever its mode byte
  EXPECT_EQ(ComputeDriveTorque(p, c, 4, 0.0, 0.8, 1.0).status, hal::DriveStatus::kWatchdogDamping);
}

}  // namespace
}  // namespace stride::sim
