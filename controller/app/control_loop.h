// One controller tick, independent of the HAL backend:
//   read state -> estimate -> behaviour -> safety -> command.
// Configure (constructor) allocates; Tick() does not allocate, lock or throw
// (tests/app/control_loop_test.cc: TickDoesNotAllocate, WalkingTicksDoNotAllocate).
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "command/command_types.h"
#include "app/controller_config.h"
#include "app/locomotion_controller.h"
#include "app/safety_layer.h"
#include "app/stand_behavior.h"
#include "estimation/state_estimator.h"
#include "hal/robot_types.h"
#include "model/robot_model.h"

namespace stride::app {

struct TickStats {
  std::uint64_t ticks = 0;
  std::uint64_t stamp_jumps = 0;              // state stamps not one control period apart
  double max_state_gap_s = 0.0;               // largest stamp difference of two states [s]
  std::uint64_t drive_damped_states = 0;      // states with a drive in watchdog damping (after the grace)
  std::uint64_t torque_limited_states = 0;    // states with a drive reporting a clipped torque
  std::uint64_t deadline_overruns = 0;        // ticks longer than timing.tick_overrun_s
  std::uint64_t consecutive_overruns = 0;     // current run of overruns
  double max_tick_s = 0.0;                    // longest tick reported [s]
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
  ControlLoop(const ControllerConfig& config, const model::RobotModel& model,
              const std::string& root, command::CommandTimeline commands,
              command::CommandChannel* channel = nullptr);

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

  const SafetyLayer& safety() const { return safety_; }
  const TickStats& stats() const { return stats_; }
  const model::BaseState& base() const { return base_; }
  const estimation::StateEstimator& estimator() const { return *estimator_; }
  // the reason of the last failed estimate (estimation::ToString): "ok" when none
  estimation::EstimateStatus last_estimate_failure() const { return last_estimate_failure_; }
  // null without the locomotion pipeline
  LocomotionController* locomotion() { return locomotion_.get(); }
  const LocomotionController* locomotion() const { return locomotion_.get(); }

 private:
  ControllerConfig config_;
  const model::RobotModel& model_;
  model::RobotData data_;
  std::unique_ptr<estimation::StateEstimator> estimator_;  // estimation.estimator
  estimation::EstimateStatus last_estimate_failure_ = estimation::EstimateStatus::kOk;
  StandBehavior stand_;
  SafetyLayer safety_;
  model::BaseState base_;
  TickStats stats_;
  std::uint64_t command_sequence_ = 0;
  std::int64_t last_stamp_ns_ = -1;
  std::int64_t drive_damping_since_ns_ = -1;  // stamp of the first damped state of the current run

  void CheckTiming(const hal::RobotState& state);
  std::unique_ptr<LocomotionController> locomotion_;
  command::CommandChannel* channel_ = nullptr;

  void PublishStatus(double t);
};

}  // namespace stride::app
