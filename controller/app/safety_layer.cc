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
  }
  return "unknown";
}

const std::array<double, 2>& SafetyLayer::Limits(int joint) const {
  switch (joint % hal::kJointsPerLeg) {
    case 0: return config_.haa_limits;
    case 1: return config_.hfe_limits;
    default: return config_.kfe_limits;
  }
}

void SafetyLayer::Trip(SafetyReason reason) {
  ++counters_.trips;
  if (reason_ == SafetyReason::kNone) reason_ = reason;
}

void SafetyLayer::Filter(const hal::RobotState& state, double roll, double pitch,
                         hal::JointCommand& command) {
  if (!latched()) {
    if (!hal::IsFinite(state) || !std::isfinite(roll) || !std::isfinite(pitch)) {
      Trip(SafetyReason::kNonFiniteState);
    } else if (!hal::IsFinite(command)) {
      Trip(SafetyReason::kNonFiniteCommand);
    } else if (std::abs(roll) > config_.max_tilt_rad || std::abs(pitch) > config_.max_tilt_rad) {
      Trip(SafetyReason::kTilt);
    } else {
      for (int j = 0; j < hal::kNumJoints; ++j) {
        const auto& l = Limits(j);
        if (state.q[j] < l[0] - config_.joint_limit_margin ||
            state.q[j] > l[1] + config_.joint_limit_margin) {
          Trip(SafetyReason::kJointLimit);
          break;
        }
      }
    }
  }
  if (latched()) {
    command = hal::MakeDampingCommand(command.sequence, command.state_sequence, config_.kd_damping);
    return;
  }
  for (int j = 0; j < hal::kNumJoints; ++j) {
    const auto& l = Limits(j);
    const double q = std::clamp(command.q_des[j], l[0], l[1]);
    if (q != command.q_des[j]) ++counters_.position_clamps;
    command.q_des[j] = q;
    const double tau = std::clamp(command.tau_ff[j], -config_.torque_limit, config_.torque_limit);
    if (tau != command.tau_ff[j]) ++counters_.torque_clamps;
    command.tau_ff[j] = tau;
  }
}

}  // namespace stride::app
