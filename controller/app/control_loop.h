// One controller tick, independent of the HAL backend:
//   read state -> estimate -> behaviour -> safety -> command.
// Configure (constructor) allocates; Tick() does not allocate, lock or throw
// (tests/app/control_loop_no_alloc_test.cc proves it).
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
  std::uint64_t stamp_jumps = 0;  // state stamps not one control period apart
};

class ControlLoop {
 public:
  ControlLoop(const ControllerConfig& config, const model::RobotModel& model);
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

  const SafetyLayer& safety() const { return safety_; }
  const TickStats& stats() const { return stats_; }
  const model::BaseState& base() const { return base_; }
  // null without the locomotion pipeline
  LocomotionController* locomotion() { return locomotion_.get(); }
  const LocomotionController* locomotion() const { return locomotion_.get(); }

 private:
  ControllerConfig config_;
  const model::RobotModel& model_;
  model::RobotData data_;
  estimation::GroundTruthEstimator estimator_;
  StandBehavior stand_;
  SafetyLayer safety_;
  model::BaseState base_;
  TickStats stats_;
  std::uint64_t command_sequence_ = 0;
  std::int64_t last_stamp_ns_ = -1;
  std::unique_ptr<LocomotionController> locomotion_;
  command::CommandChannel* channel_ = nullptr;

  void PublishStatus(double t);
};

}  // namespace stride::app
