// ZYX angles against Eigen's own rotation algebra (an independent implementation).
#include "common/rotations.h"

#include <gtest/gtest.h>

#include <random>

namespace stride::common {
namespace {

Eigen::Matrix3d RotationOf(const Eigen::Vector4d& q) {
  return Eigen::Quaterniond(q[0], q[1], q[2], q[3]).toRotationMatrix();
}

TEST(Rotations, AnglesOfRandomRotationsReproduceThem) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int i = 0; i < 1000; ++i) {
    const Eigen::Vector4d q = Eigen::Vector4d(u(rng), u(rng), u(rng), u(rng)).normalized();
    const ZyxAngles a = ZyxFromQuat(q);
    const Eigen::Matrix3d expected = RotationOf(q);
    const Eigen::Matrix3d r =
        (Eigen::AngleAxisd(a.yaw, Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(a.pitch, Eigen::Vector3d::UnitY()) *
         Eigen::AngleAxisd(a.roll, Eigen::Vector3d::UnitX()))
            .toRotationMatrix();
    EXPECT_LT((r - expected).norm(), 1e-9) << "case " << i;
    EXPECT_LE(std::abs(a.pitch), M_PI / 2);
    // Eigen's eulerAngles(2, 1, 0) is the same decomposition (up to its own branch choice)
    const Eigen::Vector3d e = expected.eulerAngles(2, 1, 0);
    const Eigen::Matrix3d re =
        (Eigen::AngleAxisd(e[0], Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(e[1], Eigen::Vector3d::UnitY()) *
         Eigen::AngleAxisd(e[2], Eigen::Vector3d::UnitX()))
            .toRotationMatrix();
    EXPECT_LT((re - r).norm(), 1e-9);
  }
}

TEST(Rotations, RoundTripInsideTheRanges) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> yaw(-M_PI + 1e-6, M_PI), pitch(-1.5, 1.5), roll(-M_PI + 1e-6, M_PI);
  for (int i = 0; i < 1000; ++i) {
    const double y = yaw(rng), p = pitch(rng), r = roll(rng);
    const Eigen::Vector4d q = QuatFromZyx(y, p, r);
    EXPECT_NEAR(q.norm(), 1.0, 1e-12);
    const ZyxAngles a = ZyxFromQuat(q);
    EXPECT_NEAR(a.yaw, y, 1e-9);
    EXPECT_NEAR(a.pitch, p, 1e-9);
    EXPECT_NEAR(a.roll, r, 1e-9);
  }
}

TEST(Rotations, ElementaryRotations) {
  const ZyxAngles yaw = ZyxFromQuat(std::cos(0.25), 0, 0, std::sin(0.25));  // 0.5 rad about z
  EXPECT_NEAR(yaw.yaw, 0.5, 1e-15);
  EXPECT_EQ(yaw.pitch, 0.0);
  EXPECT_EQ(yaw.roll, 0.0);
  const ZyxAngles pitch = ZyxFromQuat(std::cos(0.1), 0, std::sin(0.1), 0);
  EXPECT_NEAR(pitch.pitch, 0.2, 1e-15);
  const ZyxAngles roll = ZyxFromQuat(std::cos(-0.2), std::sin(-0.2), 0, 0);
  EXPECT_NEAR(roll.roll, -0.4, 1e-15);
  // close to gimbal lock (pitch 89.9 deg) the angles still reproduce the rotation
  const Eigen::Vector4d near_lock = QuatFromZyx(0.3, M_PI / 2 - 0.002, 0.2);
  const ZyxAngles a = ZyxFromQuat(near_lock);
  EXPECT_NEAR(a.pitch, M_PI / 2 - 0.002, 1e-6);
  EXPECT_LT((RotationOf(QuatFromZyx(a.yaw, a.pitch, a.roll)) - RotationOf(near_lock)).norm(), 1e-6);
  // beyond +-90 deg pitch is clamped: asin never sees |argument| > 1 from rounding
  EXPECT_EQ(ZyxFromQuat(std::sqrt(0.5), 0, std::sqrt(0.5) * (1 + 1e-15), 0).pitch, M_PI / 2);
}

}  // namespace
}  // namespace stride::common
