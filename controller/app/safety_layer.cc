#include "app/safety_layer.h"

#include <algorithm>
#include <cmath>

namespace stride::app {

const char* ToString(SafetyReason reason) {
  switch (reason) {
    case SafetyReason::kNone: return "none";
    case SafetyReason::kNonFiniteState: return "non_finite_state";
    case SafetyReason::kNonFiniteCommand: return "non_finite_command";
    case SafetyReason::kTilt: return "tilt_limit";
    case SafetyReason::kJointLimit: return "joint_limit";
    case SafetyReason::kStaleState: return "stale_state";
    case SafetyReason::kNoEstimate: return "no_state_estimate";
    case SafetyReason::kStateGap: return "state_gap";
    case SafetyReason::kDrivesDamped: return "drives_damped";
    case SafetyReason::kDeadlineOverrun: return "deadline_overrun";
    case SafetyReason::kJointVelocity: return "joint_velocity";
    case SafetyReason::kImuAttitude: return "imu_attitude";
    case SafetyReason::kImuGyroRate: return "imu_gyro_rate";
    case SafetyReason::kBaseCollapse: return "base_collapse";
    case SafetyReason::kPlanAge: return "plan_age";
    case SafetyReason::kOperatorHold: return "operator_hold";
  }
  return "unknown";
}

bool IsRecoverable(SafetyReason reason) {
  switch (reason) {
    case SafetyReason::kNone:
    case SafetyReason::kNonFiniteState:
    case SafetyReason::kNonFiniteCommand:
    case SafetyReason::kNoEstimate:
    case SafetyReason::kImuAttitude: return false;
    case SafetyReason::kTilt:
    case SafetyReason::kJointLimit:
    case SafetyReason::kStaleState:
    case SafetyReason::kStateGap:
    case SafetyReason::kDrivesDamped:
    case SafetyReason::kDeadlineOverrun:
    case SafetyReason::kJointVelocity:
    case SafetyReason::kImuGyroRate:
    case SafetyReason::kBaseCollapse:
    case SafetyReason::kPlanAge:
    case SafetyReason::kOperatorHold: return true;
  }
  return false;
}

const std::array<double, 2>& SafetyLayer::Limits(int joint) const {
  switch (Kind(joint)) {
    case 0: return config_.haa_limits;
    case 1: return config_.hfe_limits;
    default: return config_.kfe_limits;
  }
}

void SafetyLayer::Trip(SafetyReason reason) {
  ++counters_.trips;
  ++counters_.trips_by_reason[static_cast<int>(reason)];
  if (reason_ == SafetyReason::kNone || reason_ == SafetyReason::kOperatorHold) reason_ = reason;
}

void SafetyLayer::Unlatch() {
  ++counters_.recoveries;
  reason_ = SafetyReason::kNone;
}

bool SafetyLayer::ImuAttitudeBad(const hal::ImuReading& imu) const {
  double n2 = 0.0;
  for (const double v : imu.quat_world_imu) n2 += v * v;
  // all four zero: an IMU without an attitude output (hal/robot_types.h), not a fault; a
  // dead IMU shows in its rates (the estimator's stale / invalid IMU checks)
  if (n2 == 0.0) return false;
  return std::abs(std::sqrt(n2) - 1.0) > config_.imu_quat_norm_tolerance;
}

bool SafetyLayer::ImuRateBad(const hal::ImuReading& imu) const {
  for (const double w : imu.gyro_imu) {
    if (std::abs(w) > config_.max_gyro_rate) return true;
  }
  return false;
}

SafetyReason SafetyLayer::Check(const hal::RobotState& state, double roll, double pitch,
                                const hal::JointCommand& command) const {
  if (!hal::IsFinite(state) || !std::isfinite(roll) || !std::isfinite(pitch)) return SafetyReason::kNonFiniteState;
  if (!hal::IsFinite(command)) return SafetyReason::kNonFiniteCommand;
  if (ImuAttitudeBad(state.imu)) return SafetyReason::kImuAttitude;
  if (ImuRateBad(state.imu)) return SafetyReason::kImuGyroRate;
  if (std::abs(roll) > config_.max_tilt_rad || std::abs(pitch) > config_.max_tilt_rad) return SafetyReason::kTilt;
  for (int j = 0; j < hal::kNumJoints; ++j) {
    const auto& l = Limits(j);
    if (state.q[j] < l[0] - config_.joint_limit_margin || state.q[j] > l[1] + config_.joint_limit_margin) {
      return SafetyReason::kJointLimit;
    }
  }
  for (int j = 0; j < hal::kNumJoints; ++j) {
    if (std::abs(state.qd[j]) > config_.joint_velocity_limits[Kind(j)] + config_.joint_velocity_margin) {
      return SafetyReason::kJointVelocity;
    }
  }
  return SafetyReason::kNone;
}

const char* SafetyLayer::RecoveryBlocker(const hal::RobotState& state, double roll, double pitch,
                                         const RecoveryConfig& recovery) const {
  if (!hal::IsFinite(state) || !std::isfinite(roll) || !std::isfinite(pitch)) return "the state is not finite";
  if (ImuAttitudeBad(state.imu)) return "the IMU quaternion is not unit";
  if (ImuRateBad(state.imu)) return "the gyro rate is beyond safety.max_gyro_rate";
  if (std::abs(roll) > recovery.max_tilt_rad || std::abs(pitch) > recovery.max_tilt_rad) {
    return "roll or pitch beyond recovery.max_tilt_rad";
  }
  for (int j = 0; j < hal::kNumJoints; ++j) {
    const auto& l = Limits(j);
    if (state.q[j] < l[0] || state.q[j] > l[1]) return "a joint is beyond its soft limit";
    if (std::abs(state.qd[j]) > recovery.max_joint_velocity) {
      return "a joint moves faster than recovery.max_joint_velocity";
    }
    if (state.drive_status[j] == hal::DriveStatus::kWatchdogDamping ||
        state.drive_status[j] == hal::DriveStatus::kCommandRejected) {
      return "a drive is not answering (watchdog damping or rejected command)";
    }
  }
  return nullptr;
}

void SafetyLayer::Filter(const hal::RobotState& state, double roll, double pitch, hal::JointCommand& command) {
  if (!latched()) {
    const SafetyReason reason = Check(state, roll, pitch, command);
    if (reason != SafetyReason::kNone) Trip(reason);
  }
  if (latched()) {
    command = hal::MakeDampingCommand(command.sequence, command.state_sequence, config_.kd_damping);
    return;
  }
  const double limit = config_.torque_limit;
  for (int j = 0; j < hal::kNumJoints; ++j) {
    // each command value into its range
    const auto& l = Limits(j);
    const double q = std::clamp(command.q_des[j], l[0], l[1]);
    counters_.position_clamps += q != command.q_des[j];
    command.q_des[j] = q;
    const double v_max = config_.joint_velocity_limits[Kind(j)];
    const double qd = std::clamp(command.qd_des[j], -v_max, v_max);
    counters_.velocity_clamps += qd != command.qd_des[j];
    command.qd_des[j] = qd;
    const double tau = std::clamp(command.tau_ff[j], -limit, limit);
    counters_.torque_clamps += tau != command.tau_ff[j];
    command.tau_ff[j] = tau;
    const double kp = std::clamp(command.kp[j], 0.0, config_.max_kp);
    const double kd = std::clamp(command.kd[j], 0.0, config_.max_kd);
    counters_.gain_clamps += (kp != command.kp[j]) + (kd != command.kd[j]);
    command.kp[j] = kp;
    command.kd[j] = kd;
    if (command.mode[j] != hal::DriveMode::kPdTorque) continue;

    // the drive's torque at the measured state within +-torque_limit: scale the PD terms
    const double pd = kp * (command.q_des[j] - state.q[j]) + kd * (command.qd_des[j] - state.qd[j]);
    const double total = tau + pd;
    if (std::abs(total) <= limit) continue;
    const double bound = total > 0.0 ? limit : -limit;
    const double s = std::clamp((bound - tau) / pd, 0.0, 1.0);  // pd has the sign of bound - tau, |pd| > 0
    command.q_des[j] = state.q[j] + s * (command.q_des[j] - state.q[j]);
    command.qd_des[j] = state.qd[j] + s * (command.qd_des[j] - state.qd[j]);
    ++counters_.pd_torque_scalings;
  }
}

}  // namespace stride::app
