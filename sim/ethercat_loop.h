// The stride-sim main loop over EtherCAT (`stride-sim --ethercat IFNAME --bus-config
// FILE`, what `stride run --hal ethercat` starts): serves the robot's drives and IMU as
// emulated EtherCAT slaves on a raw socket (ethercat_bridge.h) with MuJoCo behind them.
//
// The bus is the clock: each cyclic frame from the master advances the world exactly
// one control period; bring-up frames are answered at once and move nothing.
// - Lock-step (`sim.mode: lockstep`, the default): the period runs inside the frame
//   (ethercat_bridge.h): the frame comes back with the state at the end of the period
//   its command acted in, the hand-over of the shared-memory lock-step, through the real
//   socket code; deterministic: two runs give the same sim_log.csv byte for byte.
// - Real time: the master paces its cycles by the wall clock (400 Hz); each frame goes
//   back at once with the state of its arrival, then the world advances one period with
//   its command until the next frame comes: a command acts one cycle after the state it
//   answers, as on a real bus.
//
// The shared-memory segment (--shm) is created as over --hal sim and carries what the
// bus does not: the state of each period for the runner's observer (progress, faults
// at simulated times), the depth frames (published before the frame that carries the
// state of the same instant goes back) and the end of the session (the shutdown flag,
// set before the answer to the last period's frame). The controller never reads the
// state from it.
//
// A master silent for `sim.controller_timeout_s` of wall time (`startup_timeout_s`
// before its first cyclic frame) is declared lost: the world goes on without frames
// for `after_controller_loss_s` of simulated time, the slaves' sync-manager watchdogs
// trip and the drives damp, then the run ends with kExitControllerLost.
#pragma once

#include "sim/sim_session.h"

namespace stride::sim {

// Needs CAP_NET_RAW. Returns the process exit code; writes what RunSimulation writes.
int RunEthercatSimulation(const SimRunOptions& options);

}  // namespace stride::sim
