// The safety layer in the controller's write path. Every command passes through
// Filter() before it reaches the HAL:
//  - a state or command with NaN/inf, an IMU attitude whose quaternion is not unit
//    (imu_quat_norm_tolerance) or a gyro axis beyond max_gyro_rate, a tilt beyond
//    max_tilt_rad, a measured joint beyond its soft limit + margin, a measured joint
//    speed beyond joint_velocity_limits + joint_velocity_margin, or a Trip() from the
//    control loop latches the safe state (all drives damping) until an accepted
//    Recover();
//  - otherwise, per joint: q* is clamped to the soft joint limits, |qd*| to
//    joint_velocity_limits, tau_ff to +-torque_limit, kp to [0, max_kp], kd to
//    [0, max_kd]; then the torque the drive will produce at the measured state,
//      tau = tau_ff + kp (q* - q) + kd (qd* - qd),
//    is bounded to +-torque_limit by scaling the PD error terms: q* and qd* move towards
//    the measured q, qd by the same factor s in [0, 1) (gains and tau_ff stay; s = 0
//    leaves tau_ff alone, which is within the bound). Every clamp and scaling is counted.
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
  kStateGap,         // states missing for longer than timing.max_state_gap_s (stall, lost link)
  kDrivesDamped,     // drives reported watchdog damping for longer than timing.max_drive_damping_s
  kDeadlineOverrun,  // timing.max_consecutive_overruns ticks in a row, or one beyond max_tick_s
  kJointVelocity,    // a measured |qd| beyond safety.joint_velocity_limits + joint_velocity_margin
  kImuAttitude,      // the IMU quaternion's norm off 1 by more than safety.imu_quat_norm_tolerance
  kImuGyroRate,      // a gyro axis beyond safety.max_gyro_rate
  kBaseCollapse,     // base height above the stance feet below the collapse fraction for the collapse time
  kPlanAge,          // walking on a motion plan older than timing.max_plan_age_s
  // not a fault: started in the safe state (stride-controller --hold-damped), held until the
  // operator's `recover`; any real trip meanwhile replaces it as the reason
  kOperatorHold,
};
inline constexpr int kNumSafetyReasons = static_cast<int>(SafetyReason::kOperatorHold) + 1;
const char* ToString(SafetyReason reason);

// Whether the operator's `recover` may end a latch for this reason. Recoverable: the
// drives damped or the robot was disturbed while the controller's own state stayed sound
// (stall, lost link, watchdog, overruns, tilt, joint limits or speed, gyro rate, collapse,
// stale plans). Not recoverable (restart the controller): a NaN in the state or in our
// own command (a sensor driver or controller bug whose cause is unknown: the estimator,
// planner and WBC state may be poisoned), no state estimate (the estimator lost track),
// a non-unit IMU quaternion (a broken IMU or driver).
bool IsRecoverable(SafetyReason reason);

struct SafetyCounters {
  std::uint64_t torque_clamps = 0;       // tau_ff beyond +-torque_limit
  std::uint64_t position_clamps = 0;     // q* beyond a soft limit
  std::uint64_t velocity_clamps = 0;     // |qd*| beyond joint_velocity_limits
  std::uint64_t gain_clamps = 0;         // kp or kd below 0 or beyond max_kp / max_kd (each gain counts)
  std::uint64_t pd_torque_scalings = 0;  // joints whose q*, qd* were pulled in to bound the PD torque
  std::uint64_t trips = 0;               // number of events that latched (or would have, once latched)
  std::array<std::uint64_t, kNumSafetyReasons> trips_by_reason{};
  std::uint64_t recoveries = 0;          // latches ended by an accepted `recover`
  std::uint64_t recoveries_refused = 0;  // `recover` requests the state or the reason did not allow
};

class SafetyLayer {
 public:
  explicit SafetyLayer(const SafetyConfig& config) : config_(config) {}

  // `roll`, `pitch` of the base (rad). Rewrites `command` in place.
  void Filter(const hal::RobotState& state, double roll, double pitch, hal::JointCommand& command);
  // Latches the safe state from outside (stale state, no estimate, timing, collapse, plan age).
  void Trip(SafetyReason reason);
  // Latches the safe state with reason kOperatorHold when nothing is latched; not counted
  // as a trip (nothing went wrong), its end by `recover` counts as a recovery.
  void Hold() {
    if (reason_ == SafetyReason::kNone) reason_ = SafetyReason::kOperatorHold;
  }

  // Why `state` is not sane enough to stand up from: nullptr when it is (finite, IMU
  // sound, roll and pitch within recovery.max_tilt_rad, every joint within its soft
  // limits and |qd| within recovery.max_joint_velocity, every drive answering: no
  // watchdog damping, no rejected command). A static string otherwise. Real-time safe.
  const char* RecoveryBlocker(const hal::RobotState& state, double roll, double pitch,
                              const RecoveryConfig& recovery) const;
  // Ends the latch (counted as a recovery). The caller checked IsRecoverable(reason())
  // and RecoveryBlocker(); the control loop is the only caller.
  void Unlatch();
  void CountRefusedRecovery() { ++counters_.recoveries_refused; }

  bool latched() const { return reason_ != SafetyReason::kNone; }
  SafetyReason reason() const { return reason_; }
  const SafetyCounters& counters() const { return counters_; }

 private:
  int Kind(int joint) const { return joint % hal::kJointsPerLeg; }
  const std::array<double, 2>& Limits(int joint) const;
  // the first reason `state` / `command` give to latch, or kNone
  SafetyReason Check(const hal::RobotState& state, double roll, double pitch, const hal::JointCommand& command) const;
  bool ImuAttitudeBad(const hal::ImuReading& imu) const;
  bool ImuRateBad(const hal::ImuReading& imu) const;

  SafetyConfig config_;
  SafetyReason reason_ = SafetyReason::kNone;
  SafetyCounters counters_;
};

}  // namespace stride::app
