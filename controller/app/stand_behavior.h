// First behaviour: stand up from wherever the robot starts (lying, crouched) to the
// nominal pose and hold it. Joint targets move along a quintic blend
//   q*(t) = q0 + s(tau) (q_nom - q0),  s = 10 tau^3 - 15 tau^4 + 6 tau^5,
//   tau = (t - t0) / duration clamped to [0, 1]
// (zero velocity and acceleration at both ends), tracked by joint PD with the
// gravity-compensation feed-forward of all four feet in contact. After a recovery the
// feed-forward ramps in linearly over `feedforward_ramp_s` (the drives were damping: no
// torque), so the first commands carry no step.
// Real-time safe after construction.
#pragma once

#include "app/controller_config.h"
#include "hal/robot_types.h"
#include "model/robot_model.h"

namespace stride::app {

class StandBehavior {
 public:
  StandBehavior(const StandConfig& config, const model::RobotModel& model);

  // Restarts the blend from the measured joint positions at time t (s); the holding
  // torques ramp from 0 to full over feedforward_ramp_s [s] (0: full at once).
  void Reset(const hal::RobotState& state, double t, double feedforward_ramp_s = 0.0);
  // Fills every joint of `command` (mode, q*, qd*, tau_ff, kp, kd).
  void Compute(const model::RobotModel& model, model::RobotData& data, double t, hal::JointCommand& command);
  // Fraction of the stand-up motion done, in [0, 1].
  double progress(double t) const;

 private:
  StandConfig config_;
  model::Vector12 q_nominal_;
  model::Vector12 q_start_;
  double t_start_ = 0.0;
  double feedforward_ramp_s_ = 0.0;
};

}  // namespace stride::app
