// The stride-sim main loop over shared memory: serves the HAL (hal/shm_transport.h)
// and steps the world.
//
// Lock-step: publish state, wait for the controller's answer, step one control
// period, repeat: deterministic and as fast as the CPU allows. Real time: one
// control period per wall-clock period (absolute sleeps on CLOCK_MONOTONIC), using
// whatever command is newest. Either way the drives fall back to damping when
// the command is older than the watchdog timeout. A controller that stops answering
// for `controller_timeout_s` is declared lost: the run continues for
// `after_controller_loss_s` of simulated time (drives damping) and then ends with
// exit code kExitControllerLost.
#pragma once

#include "sim/sim_session.h"

namespace stride::sim {

// Runs the whole simulation; returns the process exit code. Writes
// <out_dir>/sim_log.csv, <out_dir>/sim_summary.json and, with video, video.mp4.
// With options.ethercat_interface set, runs RunEthercatSimulation (ethercat_loop.h).
int RunSimulation(const SimRunOptions& options);

}  // namespace stride::sim
