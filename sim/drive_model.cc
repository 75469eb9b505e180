#include "sim/drive_model.h"

#include <algorithm>
#include <cmath>

namespace stride::sim {

DriveOutput ComputeDriveTorque(const DriveParams& p, const hal::JointCommand& c, int j, double q, double qd,
                               double command_age_s) {
  DriveOutput out;
  hal::DriveMode mode = c.mode[j];
  if (command_age_s > p.watchdog_timeout_s) {
    mode = hal::DriveMode::kDamping;
    out.status = hal::DriveStatus::kWatchdogDamping;
  }
  // a mode byte outside DriveMode (it comes through shared memory) is rejected: damping
  if (!hal::IsKnown(mode)) {
    mode = hal::DriveMode::kDamping;
    out.status = hal::DriveStatus::kCommandRejected;
  }
  double tau = 0.0;
  switch (mode) {
    case hal::DriveMode::kDisabled: tau = 0.0; break;
    case hal::DriveMode::kDamping: tau = -p.kd_damping * qd; break;
    case hal::DriveMode::kPdTorque:
      tau = c.tau_ff[j] + c.kp[j] * (c.q_des[j] - q) + c.kd[j] * (c.qd_des[j] - qd);
      break;
  }
  if (!std::isfinite(tau)) tau = -p.kd_damping * qd;  // a NaN command never reaches the motor
  const double clipped = std::clamp(tau, -p.torque_limit, p.torque_limit);
  double limit = p.torque_limit;
  if (clipped * qd > 0.0) {
    const double fade = (p.speed_limit - std::abs(qd)) / (0.2 * p.speed_limit);
    limit *= std::clamp(fade, 0.0, 1.0);
  }
  out.tau = std::clamp(clipped, -limit, limit);
  if (out.status == hal::DriveStatus::kOk && out.tau != tau) {
    out.status = hal::DriveStatus::kTorqueLimited;
  }
  return out;
}

}  // namespace stride::sim
