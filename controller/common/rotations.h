// Rotation helpers shared by the controller and the testbench: ZYX (yaw-pitch-roll)
// Euler angles of unit quaternions stored (w, x, y, z), as MuJoCo and the HAL store them.
//
// Convention: R = Rz(yaw) * Ry(pitch) * Rx(roll) (intrinsic z-y'-x''), angles in rad;
// yaw and roll in (-pi, pi], pitch in [-pi/2, pi/2]. At pitch = +-pi/2 (gimbal lock)
// yaw and roll are not determined (rounding decides them); a legged robot's base is
// never there.
// Real-time safe: no allocation, no throw.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

namespace stride::common {

struct ZyxAngles {
  double yaw = 0.0;    // rad, about world z
  double pitch = 0.0;  // rad, about the once-rotated y
  double roll = 0.0;   // rad, about the twice-rotated x
};

// Angles of the unit quaternion (w, x, y, z).
inline ZyxAngles ZyxFromQuat(double w, double x, double y, double z) {
  ZyxAngles a;
  a.roll = std::atan2(2.0 * (w * x + y * z), 1.0 - 2.0 * (x * x + y * y));
  a.pitch = std::asin(std::clamp(2.0 * (w * y - z * x), -1.0, 1.0));
  a.yaw = std::atan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z));
  return a;
}
inline ZyxAngles ZyxFromQuat(const Eigen::Vector4d& quat_wxyz) {
  return ZyxFromQuat(quat_wxyz[0], quat_wxyz[1], quat_wxyz[2], quat_wxyz[3]);
}

// The unit quaternion (w, x, y, z) of R = Rz(yaw) Ry(pitch) Rx(roll).
inline Eigen::Vector4d QuatFromZyx(double yaw, double pitch, double roll) {
  const Eigen::Quaterniond q = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) *
                               Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()) *
                               Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX());
  return {q.w(), q.x(), q.y(), q.z()};
}

}  // namespace stride::common
