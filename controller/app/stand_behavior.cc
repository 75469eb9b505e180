#include "app/stand_behavior.h"

#include <algorithm>

namespace stride::app {

StandBehavior::StandBehavior(const StandConfig& config, const model::RobotModel& model)
    : config_(config), q_nominal_(model.KeyframeJoints(config.nominal_keyframe)), q_start_(q_nominal_) {}

void StandBehavior::Reset(const hal::RobotState& state, double t, double feedforward_ramp_s) {
  for (int j = 0; j < hal::kNumJoints; ++j) q_start_[j] = state.q[j];
  t_start_ = t;
  feedforward_ramp_s_ = feedforward_ramp_s;
}

double StandBehavior::progress(double t) const { return std::clamp((t - t_start_) / config_.duration_s, 0.0, 1.0); }

void StandBehavior::Compute(const model::RobotModel& model, model::RobotData& data, double t,
                            hal::JointCommand& command) {
  const double tau = progress(t);
  const double s = tau * tau * tau * (10.0 + tau * (-15.0 + 6.0 * tau));
  const double ds = (tau > 0.0 && tau < 1.0) ? 30.0 * tau * tau * (1.0 - tau) * (1.0 - tau) / config_.duration_s : 0.0;
  model::Vector12 tau_ff = model::Vector12::Zero();
  if (config_.gravity_compensation) {
    tau_ff = model::GravityCompensationTorques(model, data, {true, true, true, true});
    if (feedforward_ramp_s_ > 0.0) tau_ff *= std::clamp((t - t_start_) / feedforward_ramp_s_, 0.0, 1.0);
  }
  for (int j = 0; j < hal::kNumJoints; ++j) {
    const int k = j % hal::kJointsPerLeg;
    const double delta = q_nominal_[j] - q_start_[j];
    command.mode[j] = hal::DriveMode::kPdTorque;
    command.q_des[j] = q_start_[j] + s * delta;
    command.qd_des[j] = ds * delta;
    command.tau_ff[j] = tau_ff[j];
    command.kp[j] = config_.kp[k];
    command.kd[j] = config_.kd[k];
  }
}

}  // namespace stride::app
