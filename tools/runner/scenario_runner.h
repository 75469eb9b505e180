// Runs one scenario end to end: generates the scene, starts stride-sim and
// stride-controller on a unique shared-memory name, supervises both (a crash or
// hang of either is reported and the other is stopped), and collects the outputs
// in <results>/<scenario>/<run>/ (a run folder, run_folders.h). Metrics are computed
// by metrics.h.
#pragma once

#include <string>

#include "tools/scenario/scenario.h"

namespace stride::runner {

struct RunOptions {
  std::string scenario_path;
  std::string results_dir = "results";
  std::string run_name;            // empty: a timestamp
  bool video = false;
  std::string bin_dir;             // folder with stride-sim and stride-controller
  std::string source_dir;          // repo root (models/, config/)
  double hang_timeout_s = 0;       // 0: 60 s + 30 x the scenario duration
  std::string command_socket;      // non-empty: stride-controller --command-socket (live commands)
};

struct ProcessOutcome {
  int exit_code = -1;      // when exited normally
  int signal = 0;          // when killed by a signal
  bool killed_by_runner = false;  // stopped because the other failed or it hung
  bool exited() const { return signal == 0 && exit_code >= 0; }
};

struct RunOutcome {
  std::string run_dir;
  ProcessOutcome sim;
  ProcessOutcome controller;
  bool hang = false;
  double wall_time_s = 0.0;
  std::string problem;     // human-readable account of what went wrong (empty if nothing)
  std::string source_dir;  // the tree the run used (robot model for the metrics)
};

// Throws config::ConfigError for a bad scenario, a run name or scenario name that is
// not one folder name, or a run folder that exists and is not a run folder the runner
// made (run_folders.h): then nothing is written or removed. Throws std::runtime_error
// for set-up failures.
RunOutcome RunScenario(const scenario::Scenario& scenario, const RunOptions& options);

// "20261213-214500": the default name of a run (or a batch) started now.
std::string RunTimestamp();

// Folder of the running executable (for finding the sibling binaries).
std::string ExecutableDir();

}  // namespace stride::runner
