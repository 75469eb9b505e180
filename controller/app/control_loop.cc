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
      safety_(config.safety) {
  // the base height above the mean foot centre in the stand keyframe: the collapse rule's 1
  model::BaseState stand;
  stand.p_world_base.z() = model.KeyframeBaseHeight(config.stand.nominal_keyframe);
  model::SetState(model_, data_, stand, model.KeyframeJoints(config.stand.nominal_keyframe), model::Vector12::Zero());
  double foot_z = 0.0;
  for (int leg = 0; leg < hal::kNumLegs; ++leg) foot_z += 0.25 * model::FootPosition(model_, data_, leg).z();
  nominal_height_above_feet_ = stand.p_world_base.z() - foot_z;
}

ControlLoop::ControlLoop(const ControllerConfig& config, const model::RobotModel& model, const std::string& root,
                         command::CommandTimeline commands, command::CommandChannel* channel)
    : ControlLoop(config, model, root) {
  locomotion_ = std::make_unique<LocomotionController>(config.locomotion, root, model, std::move(commands));
  locomotion_->ShareContacts(estimator_.get());  // the EKF's contact estimate: computed once per tick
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
  if (channel_ && channel_->commands.Acquire()) {
    const command::LiveCommand& live = channel_->commands.front();
    locomotion_->SetLiveCommand(live, t);
    if (live.recover_requests > recover_requests_seen_) {
      recover_requests_seen_ = live.recover_requests;
      recover_requested_ = true;
    }
  }

  double roll = 0.0, pitch = 0.0;
  recover_blocker_ = nullptr;
  if (!hal::IsFinite(state)) {
    safety_.Trip(SafetyReason::kNonFiniteState);
    recover_blocker_ = "the state is not finite";
  } else if (const estimation::EstimateStatus status = estimator_->Update(state, base_);
             status != estimation::EstimateStatus::kOk) {
    last_estimate_failure_ = status;
    safety_.Trip(SafetyReason::kNoEstimate);
    recover_blocker_ = "no state estimate";
  } else {
    RecordEstimate(state);
    const common::ZyxAngles angles = common::ZyxFromQuat(base_.quat_world_base);
    roll = angles.roll;
    pitch = angles.pitch;
    if (safety_.latched()) TryRecover(state, roll, pitch, t);
    if (!safety_.latched()) Behave(state, t, command);
  }
  if (recover_requested_) {  // not taken: the state was not even finite
    recover_requested_ = false;
    safety_.CountRefusedRecovery();
  }
  safety_.Filter(state, roll, pitch, command);
  if (channel_) PublishStatus(t);
}

void ControlLoop::RecordEstimate(const hal::RobotState& state) {
  model::Vector12 q;
  for (int j = 0; j < hal::kNumJoints; ++j) q[j] = state.q[j];
  estimation::BaseCovariance covariance;
  history_.Push(state.stamp_ns, base_, q, estimator_->Covariance(covariance) ? &covariance : nullptr, StanceMask());
}

// the feet on the ground (for the map's drift correction): walking, the legs the gait has
// in stance that the contact estimate also has in contact (of the previous tick: this
// tick's comes in Behave); none while the stand-up behaviour holds the robot (no contact
// estimate runs then, and a robot that is carried or rising from a crouch is not known to
// stand on its feet)
std::uint8_t ControlLoop::StanceMask() const {
  if (!locomotion_ || stand_active_) return 0;
  std::uint8_t mask = 0;
  for (int leg = 0; leg < hal::kNumLegs; ++leg) {
    if (locomotion_->scheduler().stance(leg) && locomotion_->contact_estimator().contact(leg)) mask |= 1u << leg;
  }
  return mask;
}

// the stand-up behaviour, or the locomotion pipeline once it took over; then the rules
// that need the model's kinematics
void ControlLoop::Behave(const hal::RobotState& state, double t, hal::JointCommand& command) {
  model::Vector12 q, qd;
  for (int j = 0; j < hal::kNumJoints; ++j) {
    q[j] = state.q[j];
    qd[j] = state.qd[j];
  }
  model::SetState(model_, data_, base_, q, qd);
  const double dt = 1.0 / config_.control_rate_hz;
  if (locomotion_ && stand_active_ && resume_locomotion_ &&
      stand_.progress(t - config_.locomotion.stand_hold_s) >= 1.0) {
    locomotion_->Start(model_, data_, base_, t);
    stand_active_ = false;
    plans_seen_ = locomotion_->stats().plans_received;
    plan_t_ = t;
  }
  if (locomotion_ && !stand_active_) {
    locomotion_->EstimateContacts(model_, data_, state);
    locomotion_->Compute(model_, data_, base_, q, qd, t, dt, command);
    CheckPlanAge(t);
  } else {
    stand_.Compute(model_, data_, t, command);
  }
  CheckCollapse(t);
}

// The planner hands plans over through the locomotion controller's triple buffer; a new
// one shows as plans_received counting up. Standing needs none (the age restarts). Walking
// on an old one sends the swings to stale footholds; a stop through the pipeline (velocity
// ramp, the swings in flight finish) runs on the same stale plan, and the stand-up
// behaviour assumes four feet on the ground: no stop is safe without the planner, so it
// latches (recoverable: `recover` stands the robot up again).
void ControlLoop::CheckPlanAge(double t) {
  const std::uint64_t plans = locomotion_->stats().plans_received;
  if (plans != plans_seen_ || locomotion_->scheduler().mode() == gait::GaitMode::kStand) {
    plans_seen_ = plans;
    plan_t_ = t;
    return;
  }
  const double age = t - plan_t_;
  stats_.max_plan_age_s = std::max(stats_.max_plan_age_s, age);
  if (age > config_.timing.max_plan_age_s) safety_.Trip(SafetyReason::kPlanAge);
}

// Judged once the stand-up is done: the stance feet are the scheduler's while walking,
// all four while the stand-up behaviour holds the robot; no foot in stance (a flight
// phase) keeps the current judgement.
void ControlLoop::CheckCollapse(double t) {
  if (stand_active_ && stand_.progress(t) < 1.0) {
    collapse_since_t_ = -1.0;
    return;
  }
  double foot_z = 0.0;
  int stance = 0;
  for (int leg = 0; leg < hal::kNumLegs; ++leg) {
    if (!stand_active_ && !locomotion_->scheduler().stance(leg)) continue;
    foot_z += model::FootPosition(model_, data_, leg).z();
    ++stance;
  }
  if (stance == 0) return;
  const double fraction = (base_.p_world_base.z() - foot_z / stance) / nominal_height_above_feet_;
  stats_.min_base_height_fraction = std::min(stats_.min_base_height_fraction, fraction);
  if (fraction >= config_.safety.base_collapse_fraction) {
    collapse_since_t_ = -1.0;
    return;
  }
  if (collapse_since_t_ < 0.0) collapse_since_t_ = t;
  if (t - collapse_since_t_ >= config_.safety.base_collapse_time_s) safety_.Trip(SafetyReason::kBaseCollapse);
}

// Latched: is the state sane to stand up from, and did the operator ask? Then the stand-up
// starts again from the measured pose (the drives were damping: its holding torques ramp
// in from zero) and the latch ends.
void ControlLoop::TryRecover(const hal::RobotState& state, double roll, double pitch, double t) {
  recover_blocker_ = safety_.RecoveryBlocker(state, roll, pitch, config_.recovery);
  if (recover_blocker_ == nullptr && state_gap_s_ > config_.timing.max_state_gap_s) {
    recover_blocker_ = "the state is not fresh (a gap beyond timing.max_state_gap_s)";
  }
  if (recover_blocker_ == nullptr && stats_.consecutive_overruns > 0) {
    recover_blocker_ = "ticks still overrun their deadline";
  }
  if (!recover_requested_) return;
  recover_requested_ = false;
  if (!IsRecoverable(safety_.reason()) || recover_blocker_ != nullptr) {
    safety_.CountRefusedRecovery();
    return;
  }
  safety_.Unlatch();
  stand_.Reset(state, t, config_.recovery.feedforward_ramp_s);
  // the pipeline restarts cleanly only from a stand (as at the first takeover)
  if (locomotion_ && !stand_active_) resume_locomotion_ = locomotion_->scheduler().mode() == gait::GaitMode::kStand;
  stand_active_ = true;
  drive_damping_since_ns_ = -1;
  collapse_since_t_ = -1.0;
}

// A stall or a lost link shows as a gap in the state stamps (the robot's clock went on)
// and, when it outlasts the drives' watchdog, as watchdog damping in the drive status:
// the robot sagged meanwhile, so resuming the gains would yank it back. Both latch.
void ControlLoop::CheckTiming(const hal::RobotState& state) {
  if (last_stamp_ns_ >= 0) {
    const double gap_s = static_cast<double>(state.stamp_ns - last_stamp_ns_) * 1e-9;
    stats_.max_state_gap_s = std::max(stats_.max_state_gap_s, gap_s);
    state_gap_s_ = gap_s;
    if (gap_s > config_.timing.max_state_gap_s) safety_.Trip(SafetyReason::kStateGap);
  }
  // a drive that rejected its command damps as well
  bool damped = false, limited = false, rejected = false;
  for (const hal::DriveStatus s : state.drive_status) {
    damped |= s == hal::DriveStatus::kWatchdogDamping || s == hal::DriveStatus::kCommandRejected;
    limited |= s == hal::DriveStatus::kTorqueLimited;
    rejected |= s == hal::DriveStatus::kCommandRejected;
  }
  stats_.torque_limited_states += limited;
  stats_.command_rejected_states += rejected;
  if (stats_.ticks < static_cast<std::uint64_t>(config_.timing.start_grace_ticks)) {
    stats_.drive_damped_states_in_grace += damped;
    return;
  }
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
  s.stage = !stand_active_       ? command::ControllerStage::kLocomotion
            : resume_locomotion_ ? command::ControllerStage::kStandingUp
                                 : command::ControllerStage::kStandingAfterRecovery;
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
  s.safety_recoverable = safety_.latched() && IsRecoverable(safety_.reason());
  s.recover_blocker = recover_blocker_;
  s.recoveries = safety_.counters().recoveries;
  s.safety_trips = safety_.counters().trips;
  s.torque_clamps = safety_.counters().torque_clamps;
  s.position_clamps = safety_.counters().position_clamps;
  s.wbc_failed = l.stats().wbc_failed;
  s.plans_received = l.stats().plans_received;
  channel_->status.Publish();
}

}  // namespace stride::app
