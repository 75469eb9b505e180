// Bit-for-bit equality of HAL states, member by member (a memcmp of the structs would also
// compare their padding, and clang-tidy rightly flags it): doubles by their bits, so 0.0
// and -0.0 differ and a NaN equals itself, as "the same bytes on the wire" means. Used by
// the EKF's hung-IMU check (a stuck sensor repeats its words) and by tests that require
// identical states. Real-time safe: no allocation, no throw.
#pragma once

#include <array>
#include <bit>
#include <cstddef>
#include <cstdint>

#include "hal/robot_types.h"

namespace stride::hal {

template <std::size_t N>
bool SameBits(const std::array<double, N>& a, const std::array<double, N>& b) {
  for (std::size_t i = 0; i < N; ++i) {
    if (std::bit_cast<std::uint64_t>(a[i]) != std::bit_cast<std::uint64_t>(b[i])) return false;
  }
  return true;
}

inline bool SameBits(const ImuReading& a, const ImuReading& b) {
  return SameBits(a.quat_world_imu, b.quat_world_imu) && SameBits(a.gyro_imu, b.gyro_imu) &&
         SameBits(a.accel_imu, b.accel_imu);
}

inline bool SameBits(const GroundTruth& a, const GroundTruth& b) {
  return a.valid == b.valid && SameBits(a.p_world_base, b.p_world_base) &&
         SameBits(a.quat_world_base, b.quat_world_base) && SameBits(a.v_world_base, b.v_world_base) &&
         SameBits(a.omega_base, b.omega_base) && a.foot_contact == b.foot_contact &&
         SameBits(a.foot_normal_force, b.foot_normal_force);
}

inline bool SameBits(const RobotState& a, const RobotState& b) {
  return a.sequence == b.sequence && a.stamp_ns == b.stamp_ns && SameBits(a.q, b.q) && SameBits(a.qd, b.qd) &&
         SameBits(a.tau, b.tau) && a.drive_status == b.drive_status && SameBits(a.imu, b.imu) &&
         SameBits(a.truth, b.truth);
}

}  // namespace stride::hal
