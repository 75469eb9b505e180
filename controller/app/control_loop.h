// One controller tick, independent of the HAL backend:
//   read state -> estimate -> behaviour -> safety -> command.
// The behaviour is the stand-up (StandBehavior) until it is done and stand_hold_s has
// passed, then the locomotion pipeline. The loop's own safety rules (each latches the
// SafetyLayer): the timing rules (CheckTiming, ReportTickDuration), base collapse
// (base height above the mean stance foot centre below safety.base_collapse_fraction of
// the stand keyframe's for safety.base_collapse_time_s; judged once the stand-up is done)
// and plan age (walking, no new motion plan for timing.max_plan_age_s).
// Recovery: a latch ends only by the operator's `recover` (command socket:
// LiveCommand::recover_requests, or RequestRecover()), taken by the next tick when the
// reason is recoverable (IsRecoverable) and the state sane (SafetyLayer::RecoveryBlocker,
// a fresh state, no overrunning ticks); the stand-up then starts again from the measured
// pose with its holding torques ramped in over recovery.feedforward_ramp_s. The locomotion
// pipeline takes over again after it if it was standing when the latch came; a latch
// while walking leaves the robot standing in the stand-up behaviour (the gait phase and
// the swings in flight cannot be restarted; ControllerStage::kStandingAfterRecovery).
// Every good estimate goes into a 0.32 s history (estimate_history(): stamp, base state,
// joints, covariance) from which a depth frame gets the estimate of its exposure time.
// Configure (constructor) allocates; Tick() does not allocate, lock or throw
// (tests/app/control_loop_test.cc: TickDoesNotAllocate, WalkingTicksDoNotAllocate).
#pragma once

#include <cstdint>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "app/controller_config.h"
#include "app/locomotion_controller.h"
#include "app/safety_layer.h"
#include "app/stand_behavior.h"
#include "command/command_types.h"
#include "estimation/estimate_history.h"
#include "estimation/state_estimator.h"
#include "hal/robot_types.h"
#include "model/robot_model.h"

namespace stride::app {

struct TickStats {
  std::uint64_t ticks = 0;
  std::uint64_t stamp_jumps = 0;                   // state stamps not one control period apart
  double max_state_gap_s = 0.0;                    // largest stamp difference of two states [s]
  std::uint64_t drive_damped_states = 0;           // states with a drive in watchdog damping (after the grace)
  std::uint64_t drive_damped_states_in_grace = 0;  // the same within timing.start_grace_ticks (expected)
  std::uint64_t command_rejected_states = 0;       // states with a drive that rejected its command (it damps)
  std::uint64_t torque_limited_states = 0;         // states with a drive reporting a clipped torque
  std::uint64_t deadline_overruns = 0;             // ticks longer than timing.tick_overrun_s
  std::uint64_t consecutive_overruns = 0;          // current run of overruns
  double max_tick_s = 0.0;                         // longest tick reported [s]
  double max_plan_age_s = 0.0;                     // oldest motion plan walked on [s]
  // lowest base height above the stance feet as a fraction of the stand's (inf: never judged)
  double min_base_height_fraction = std::numeric_limits<double>::infinity();
};

class ControlLoop {
 public:
  // `root`: the folder the config's paths are relative to (the EKF's and the contact
  // estimator's files when estimation.estimator is ekf); empty: the working directory.
  ControlLoop(const ControllerConfig& config, const model::RobotModel& model, const std::string& root = "");
  // With the locomotion pipeline: after the stand-up (+ stand_hold_s) it takes over
  // (model/config paths relative to `root`) and follows the operator: the command
  // timeline (may be empty) and, with a `channel`, live commands (the newest of the two
  // wins). With a channel every tick also publishes a command::ControllerStatus. The channel
  // must outlive the loop.
  ControlLoop(const ControllerConfig& config, const model::RobotModel& model, const std::string& root,
              command::CommandTimeline commands, command::CommandChannel* channel = nullptr);

  // Computes the command answering `state`. Always produces a command: when
  // anything is wrong it is the safe damping command.
  void Tick(const hal::RobotState& state, hal::JointCommand& command);
  // The HAL reported no state in time: latch the safe state.
  void ReportStaleState() { safety_.Trip(SafetyReason::kStaleState); }
  // Wall time the last tick took (state read to command written) [s]: overruns are
  // counted; one tick beyond timing.max_tick_s latches the safe state (the next command
  // damps), and so do timing.max_consecutive_overruns in a row when `real_time` (in
  // lock-step the world waits for the command: a busy machine's overruns harm nothing
  // there). Real-time safe.
  void ReportTickDuration(double seconds, bool real_time);
  // The operator's `recover` without a command channel: the next tick tries it (see the
  // top of this file). Real-time safe.
  void RequestRecover() { recover_requested_ = true; }
  // Before the first tick: hold the safe state (every drive damping) until the operator's
  // `recover` (reason operator_hold, recoverable); the stand-up then starts from the
  // measured pose as after any recovery, and the pipeline takes over after it.
  void HoldDamped() { safety_.Hold(); }
  // latched: why the last state is not sane to recover from (a static string), or null
  const char* recover_blocker() const { return recover_blocker_; }
  // the stand-up behaviour commands the robot (at the start, or after a recovery)
  bool standing_up() const { return stand_active_; }

  const SafetyLayer& safety() const { return safety_; }
  const TickStats& stats() const { return stats_; }
  const model::BaseState& base() const { return base_; }
  const estimation::StateEstimator& estimator() const { return *estimator_; }
  // the reason of the last failed estimate (estimation::ToString): "ok" when none
  estimation::EstimateStatus last_estimate_failure() const { return last_estimate_failure_; }
  // every good estimate of the last 0.32 s with its stamp, joints and covariance: a depth
  // frame is fused at the estimate of its exposure time (ControllerRuntime)
  const estimation::EstimateHistory& estimate_history() const { return history_; }
  // null without the locomotion pipeline
  LocomotionController* locomotion() { return locomotion_.get(); }
  const LocomotionController* locomotion() const { return locomotion_.get(); }

 private:
  ControllerConfig config_;
  const model::RobotModel& model_;
  model::RobotData data_;
  std::unique_ptr<estimation::StateEstimator> estimator_;  // estimation.estimator
  estimation::EstimateStatus last_estimate_failure_ = estimation::EstimateStatus::kOk;
  estimation::EstimateHistory history_;
  StandBehavior stand_;
  SafetyLayer safety_;
  model::BaseState base_;
  TickStats stats_;
  std::uint64_t command_sequence_ = 0;
  std::int64_t last_stamp_ns_ = -1;
  std::int64_t drive_damping_since_ns_ = -1;  // stamp of the first damped state of the current run

  // recovery (see the top of this file)
  bool stand_active_ = true;       // the stand-up behaviour commands the robot
  bool resume_locomotion_ = true;  // the locomotion pipeline takes over after it
  bool recover_requested_ = false;
  std::uint64_t recover_requests_seen_ = 0;
  const char* recover_blocker_ = nullptr;
  double state_gap_s_ = 0.0;  // stamp difference of this state and the previous one [s]
  // plan age: plans_received when last seen to change, and when
  std::uint64_t plans_seen_ = 0;
  double plan_t_ = 0.0;
  // base collapse
  double nominal_height_above_feet_ = 0.5;  // [m] the stand keyframe's
  double collapse_since_t_ = -1.0;          // [s] first state of the current run below the fraction

  void CheckTiming(const hal::RobotState& state);
  void RecordEstimate(const hal::RobotState& state);
  std::uint8_t StanceMask() const;
  void TryRecover(const hal::RobotState& state, double roll, double pitch, double t);
  void Behave(const hal::RobotState& state, double t, hal::JointCommand& command);
  void CheckPlanAge(double t);
  void CheckCollapse(double t);
  std::unique_ptr<LocomotionController> locomotion_;
  command::CommandChannel* channel_ = nullptr;

  void PublishStatus(double t);
};

}  // namespace stride::app
