#include "hal/robot_types.h"

#include <cmath>

namespace stride::hal {
namespace {

template <size_t N>
bool AllFinite(const std::array<double, N>& values) {
  for (double v : values)
    if (!std::isfinite(v)) return false;
  return true;
}

}  // namespace

JointCommand MakeDampingCommand(std::uint64_t sequence, std::uint64_t state_sequence, double kd) {
  JointCommand c;
  c.sequence = sequence;
  c.state_sequence = state_sequence;
  c.mode.fill(DriveMode::kDamping);
  c.kd.fill(kd);
  return c;
}

bool IsKnown(DriveMode mode) {
  switch (mode) {
    case DriveMode::kDisabled:
    case DriveMode::kDamping:
    case DriveMode::kPdTorque: return true;
  }
  return false;
}

bool HasKnownModes(const JointCommand& c) {
  for (const DriveMode m : c.mode)
    if (!IsKnown(m)) return false;
  return true;
}

bool IsFinite(const RobotState& s) {
  return AllFinite(s.q) && AllFinite(s.qd) && AllFinite(s.tau) && AllFinite(s.imu.quat_world_imu) &&
         AllFinite(s.imu.gyro_imu) && AllFinite(s.imu.accel_imu) && AllFinite(s.truth.p_world_base) &&
         AllFinite(s.truth.quat_world_base) && AllFinite(s.truth.v_world_base) && AllFinite(s.truth.omega_base);
}

bool IsFinite(const JointCommand& c) {
  return AllFinite(c.q_des) && AllFinite(c.qd_des) && AllFinite(c.tau_ff) && AllFinite(c.kp) && AllFinite(c.kd);
}

const char* ToString(DepthModel model) {
  switch (model) {
    case DepthModel::kIdeal: return "ideal";
    case DepthModel::kStereoNoise: return "stereo_noise";
    case DepthModel::kSgbm: return "sgbm";
  }
  return "?";
}

}  // namespace stride::hal
