// The safety layer in the controller's write path. Every command passes through
// Filter() before it reaches the HAL:
//  - a state or command with NaN/inf, a tilt beyond max_tilt_rad, a measured joint
//    beyond its soft limit + margin, or a reported stale state latches the safe
//    state (all drives damping) for the rest of the run;
//  - otherwise q* is clamped to the soft joint limits and tau_ff to +-torque_limit
//    (each clamp is counted).
// Real-time safe: no allocation, no throw; problems are counters and a latched reason.
#pragma once

#include <array>
#include <cstdint>

#include "app/controller_config.h"
#include "hal/robot_types.h"

namespace stride::app {

enum class SafetyReason : std::uint8_t {
  kNone = 0,
  kNonFiniteState,
  kNonFiniteCommand,
  kTilt,
  kJointLimit,
  kStaleState,
  kNoEstimate,
  kStateGap,        // states missing for longer than timing.max_state_gap_s (stall, lost link)
  kDrivesDamped,    // drives reported watchdog damping for longer than timing.max_drive_damping_s
  kDeadlineOverrun, // timing.max_consecutive_overruns ticks in a row, or one beyond max_tick_s
};
const char* ToString(SafetyReason reason);

struct SafetyCounters {
  std::uint64_t torque_clamps = 0;
  std::uint64_t position_clamps = 0;
  std::uint64_t trips = 0;  // number of events that latched (or would have, once latched)
};

class SafetyLayer {
 public:
  explicit SafetyLayer(const SafetyConfig& config) : config_(config) {}

  // `roll`, `pitch` of the base (rad). Rewrites `command` in place.
  void Filter(const hal::RobotState& state, double roll, double pitch, hal::JointCommand& command);
  // Latches the safe state from outside (stale state, no estimate).
  void Trip(SafetyReason reason);

  bool latched() const { return reason_ != SafetyReason::kNone; }
  SafetyReason reason() const { return reason_; }
  const SafetyCounters& counters() const { return counters_; }

 private:
  const std::array<double, 2>& Limits(int joint) const;

  SafetyConfig config_;
  SafetyReason reason_ = SafetyReason::kNone;
  SafetyCounters counters_;
};

}  // namespace stride::app
