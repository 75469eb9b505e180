#include "hal/robot_types.h"

#include <gtest/gtest.h>

#include <cmath>

namespace stride::hal {
namespace {

TEST(RobotTypes, DampingCommandDampsEveryJoint) {
  const JointCommand c = MakeDampingCommand(3, 2, 1.5);
  for (int j = 0; j < kNumJoints; ++j) {
    EXPECT_EQ(c.mode[j], DriveMode::kDamping);
    EXPECT_DOUBLE_EQ(c.kd[j], 1.5);
    EXPECT_DOUBLE_EQ(c.kp[j], 0.0);
    EXPECT_DOUBLE_EQ(c.tau_ff[j], 0.0);
  }
}

TEST(RobotTypes, FinitenessChecksEveryField) {
  RobotState s;
  EXPECT_TRUE(IsFinite(s));
  s.imu.gyro_imu[1] = NAN;
  EXPECT_FALSE(IsFinite(s));
  JointCommand c;
  EXPECT_TRUE(IsFinite(c));
  c.kd[11] = INFINITY;
  EXPECT_FALSE(IsFinite(c));
}

TEST(RobotTypes, OnlyTheThreeDriveModesAreKnown) {
  EXPECT_TRUE(IsKnown(DriveMode::kDisabled));
  EXPECT_TRUE(IsKnown(DriveMode::kDamping));
  EXPECT_TRUE(IsKnown(DriveMode::kPdTorque));
  EXPECT_FALSE(IsKnown(static_cast<DriveMode>(3)));
  EXPECT_FALSE(IsKnown(static_cast<DriveMode>(255)));
  JointCommand c = MakeDampingCommand(1, 1, 2.0);
  EXPECT_TRUE(HasKnownModes(c));
  c.mode[11] = static_cast<DriveMode>(200);
  EXPECT_FALSE(HasKnownModes(c));
}

}  // namespace
}  // namespace stride::hal
