// The stride-sim main loop: serves the HAL over shared memory and steps the world.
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

#include <string>

#include "scenarios/parser/scenario.h"

namespace stride::sim {

inline constexpr int kExitOk = 0;
inline constexpr int kExitFailure = 1;
inline constexpr int kExitBadInput = 2;
inline constexpr int kExitControllerLost = 3;
inline constexpr int kExitUnstable = 4;

struct SimRunOptions {
  scenario::Scenario scenario;
  std::string scene_path;
  std::string shm_name;
  std::string out_dir;
  bool video = false;
};

// Runs the whole simulation; returns the process exit code. Writes
// <out_dir>/sim_log.csv, <out_dir>/sim_summary.json and, with video, video.mp4.
int RunSimulation(const SimRunOptions& options);

}  // namespace stride::sim
