#include "app/control_loop.h"

#include <algorithm>
#include <cmath>

#include "common/rotations.h"
#include "estimation/contact_config.h"
#include "estimation/ekf_state_estimator.h"

namespace stride::app {
namespace {

std::unique_ptr<estimation::StateEstimator> MakeEstimator(const ControllerConfig& config,
                                                          const model::RobotModel& model, const std::string& root) {
  if (config.estimation.estimator != "ekf") return std::make_unique<estimation::GroundTruthEstimator>();
  const auto path = [&](const std::string& p) { return root.empty() ? p : root + "/" + p; };
  return std::make_unique<estimation::EkfStateEstimator>(
      model, estimation::LoadEkfConfigFile(path(config.estimation.ekf_config)),
      estimation::LoadContactConfigFile(path(config.locomotion.contact_config)).estimator);
}

}  // namespace

ControlLoop::ControlLoop(const ControllerConfig& config, const model::RobotModel& model, const std::string& root)
    : config_(config),
      model_(model),
      data_(model),
      estimator_(MakeEstimator(config, model, root)),
      stand_(config.stand, model),
      safety_(config.safety) {}

ControlLoop::ControlLoop(const ControllerConfig& config, const model::RobotModel& model,
                         const std::string& root, command::CommandTimeline commands,
                         command::CommandChannel* channel)
    : ControlLoop(config, model, root) {
  locomotion_ = std::make_unique<LocomotionController>(config.locomotion, root, model, std::move(commands));
  channel_ = channel;
}

void ControlLoop::Tick(const hal::RobotState& state, hal::JointCommand& command) {
  // start from the safe command every tick so nothing stale survives
  command = hal::MakeDampingCommand(++command_sequence_, state.sequence, config_.safety.kd_damping);
  const double t = state.stamp_ns * 1e-9;
  const std::int64_t period_ns = std::llround(1e9 / config_.control_rate_hz);
  if (last_stamp_ns_ >= 0 && std::llabs(state.stamp_ns - last_stamp_ns_ - period_ns) > period_ns / 10) {
    ++stats_.stamp_jumps;
  }
  if (stats_.ticks == 0) stand_.Reset(state, t);
  CheckTiming(state);
  last_stamp_ns_ = state.stamp_ns;
  ++stats_.ticks;
  // the newest live command (lock-free; waits in the pipeline during the stand-up)
  if (channel_ && channel_->commands.Acquire()) locomotion_->SetLiveCommand(channel_->commands.front(), t);

  double roll = 0.0, pitch = 0.0;
  if (!hal::IsFinite(state)) {
    safety_.Trip(SafetyReason::kNonFiniteState);
  } else if (const estimation::EstimateStatus status = estimator_->Update(state, base_);
             status != estimation::EstimateStatus::kOk) {
    last_estimate_failure_ = status;
    safety_.Trip(SafetyReason::kNoEstimate);
  } else if (!safety_.latched()) {
    const common::ZyxAngles angles = common::ZyxFromQuat(base_.quat_world_base);
    roll = angles.roll;
    pitch = angles.pitch;
    model::Vector12 q, qd;
    for (int j = 0; j < hal::kNumJoints; ++j) {
      q[j] = state.q[j];
      qd[j] = state.qd[j];
    }
    model::SetState(model_, data_, base_, q, qd);
    const double dt = 1.0 / config_.control_rate_hz;
    if (locomotion_ && !locomotion_->started() && stand_.progress(t - config_.locomotion.stand_hold_s) >= 1.0) {
      locomotion_->Start(model_, data_, base_, t);
    }
    if (locomotion_ && locomotion_->started()) {
      locomotion_->EstimateContacts(model_, data_, state);
      locomotion_->Compute(model_, data_, base_, q, qd, t, dt, command);
    } else {
      stand_.Compute(model_, data_, t, command);
    }
  }
  safety_.Filter(state, roll, pitch, command);
  if (channel_) PublishStatus(t);
}

// A stall or a lost link shows as a gap in the state stamps (the robot's clock went on)
// and, when it outlasts the drives' watchdog, as watchdog damping in the drive status:
// the robot sagged meanwhile, so resuming the gains would yank it back. Both latch.
void ControlLoop::CheckTiming(const hal::RobotState& state) {
  if (last_stamp_ns_ >= 0) {
    const double gap_s = static_cast<double>(state.stamp_ns - last_stamp_ns_) * 1e-9;
    stats_.max_state_gap_s = std::max(stats_.max_state_gap_s, gap_s);
    if (gap_s > config_.timing.max_state_gap_s) safety_.Trip(SafetyReason::kStateGap);
  }
  bool damped = false, limited = false;
  for (const hal::DriveStatus s : state.drive_status) {
    damped |= s == hal::DriveStatus::kWatchdogDamping;
    limited |= s == hal::DriveStatus::kTorqueLimited;
  }
  stats_.torque_limited_states += limited;
  if (stats_.ticks < static_cast<std::uint64_t>(config_.timing.start_grace_ticks)) return;
  if (!damped) {
    drive_damping_since_ns_ = -1;
    return;
  }
  ++stats_.drive_damped_states;
  // damping is known from this state on (it began somewhere before it, perhaps in a gap
  // that the gap rule judges): a single late state is not a damped period
  if (drive_damping_since_ns_ < 0) drive_damping_since_ns_ = state.stamp_ns;
  if (static_cast<double>(state.stamp_ns - drive_damping_since_ns_) * 1e-9 > config_.timing.max_drive_damping_s) {
    safety_.Trip(SafetyReason::kDrivesDamped);
  }
}

void ControlLoop::ReportTickDuration(double seconds, bool real_time) {
  stats_.max_tick_s = std::max(stats_.max_tick_s, seconds);
  if (seconds > config_.timing.tick_overrun_s) {
    ++stats_.deadline_overruns;
    ++stats_.consecutive_overruns;
  } else {
    stats_.consecutive_overruns = 0;
  }
  const bool persistent =
      stats_.consecutive_overruns >= static_cast<std::uint64_t>(config_.timing.max_consecutive_overruns);
  if (seconds > config_.timing.max_tick_s || (real_time && persistent)) {
    safety_.Trip(SafetyReason::kDeadlineOverrun);
  }
}

void ControlLoop::PublishStatus(double t) {
  command::ControllerStatus& s = channel_->status.back();
  const LocomotionController& l = *locomotion_;
  s.ticks = stats_.ticks;
  s.t = t;
  s.stage = l.started() ? command::ControllerStage::kLocomotion : command::ControllerStage::kStandingUp;
  s.gait_mode = l.scheduler().mode();
  s.gait = l.scheduler().gait_index();
  s.request = l.operator_request();
  s.source = l.command_source();
  const Eigen::Vector3d v = l.commanded_velocity();
  s.velocity_ramped = {v.x(), v.y(), v.z()};
  s.live_seq_applied = channel_->commands.front().seq;
  s.live_commands_applied = l.live_commands_applied();
  s.safety_latched = safety_.latched();
  s.safety_reason = ToString(safety_.reason());
  s.safety_trips = safety_.counters().trips;
  s.torque_clamps = safety_.counters().torque_clamps;
  s.position_clamps = safety_.counters().position_clamps;
  s.wbc_failed = l.stats().wbc_failed;
  s.plans_received = l.stats().plans_received;
  channel_->status.Publish();
}

}  // namespace stride::app
