// The per-joint drive model of stride-sim (an ANYdrive-like series-elastic drive
// seen from its command interface). Runs at every physics step.
//
//   kPdTorque:  tau = tau_ff + kp (q* - q) + kd (qd* - qd)
//   kDamping:   tau = -kd_damping qd           (also when the command is stale)
//   kDisabled:  tau = 0
//   any other mode byte: damping, status kCommandRejected (the byte crossed shared
//   memory; a drive never guesses what it meant)
// then the torque is clipped to +-torque_limit, and torque that would drive the
// joint faster in its direction of motion fades linearly to zero between
// 0.8 and 1.0 of speed_limit (the drive's torque-speed envelope).
// Watchdog: a command older than watchdog_timeout_s makes the drive damp, as an
// EtherCAT drive does when its process data stops arriving.
#pragma once

#include "hal/robot_types.h"

namespace stride::sim {

struct DriveParams {
  double torque_limit = 80.0;        // N m
  double speed_limit = 7.5;          // rad/s
  double kd_damping = 2.0;           // N m s/rad, damping mode and watchdog fallback
  double watchdog_timeout_s = 0.01;  // s of (simulated) time without a new command
};

struct DriveOutput {
  double tau = 0.0;  // N m, applied
  hal::DriveStatus status = hal::DriveStatus::kOk;
};

// `command_age_s`: time since the command was received.
DriveOutput ComputeDriveTorque(const DriveParams& params, const hal::JointCommand& command, int joint, double q,
                               double qd, double command_age_s);

}  // namespace stride::sim
