// The stride-sim main loop over EtherCAT (`stride-sim --ethercat IFNAME --bus-config
// FILE`, what `stride run --hal ethercat` starts): serves the robot's drives and IMU as
// emulated EtherCAT slaves on a raw socket (ethercat_bridge.h) with MuJoCo behind them.
//
// The bus is the clock: each cyclic frame from the master advances the world exactly
// one control period (lock-step through the real socket code; deterministic: two runs
// give the same sim_log.csv byte for byte); bring-up frames are answered at once. With
// `sim.mode: realtime` it is the master that paces its cycles by the wall clock, the
// simulated time still advances one period per cyclic frame.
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
