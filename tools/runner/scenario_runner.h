// Runs one scenario end to end: generates the scene, starts stride-sim and
// stride-controller on a unique shared-memory name, supervises both (a crash or
// hang of either is reported and the other is stopped), and collects the outputs
// in <results>/<scenario>/<run>/ (a run folder, run_folders.h). Metrics are computed
// by metrics.h. The folder's run.json, written before the processes start, records how
// they were started: {"hal": "sim" | "ethercat", "blind": bool, "video": bool,
// "controller_args": [...], "sim_args": [...]}.
//
// hal "ethercat": both processes run in a private network namespace with one veth pair
// (private_network.h; needs root): stride-sim serves the drives and the IMU as EtherCAT
// slaves on one end (--ethercat ecs0 --bus-config FILE, sim/ethercat_loop.h), and
// stride-controller's master drives them from the other (--hal ethercat --interface
// ecm0 --bus-config FILE); the shared-memory segment remains the side channel for the
// runner's observer, the depth frames and the end of the session. The run is scored
// like any other, from the simulator's logs.
//
// Each child runs in its own process group (a Ctrl-C at the terminal reaches only the
// runner, which stops the children in order) and gets SIGTERM should the runner die.
// The runner stops a child with SIGTERM and, after RunOptions::stop_grace_s, SIGKILL;
// always the controller first: on SIGTERM it sends one safe damping command and exits.
#pragma once

#include <atomic>
#include <functional>
#include <string>
#include <vector>

#include "scenarios/parser/scenario.h"
#include "tools/runner/progress.h"

namespace stride::runner {

struct RunOptions {
  std::string scenario_path;
  std::string results_dir = "results";
  std::string run_name;  // empty: a timestamp
  bool video = false;
  std::string bin_dir;         // folder with stride-sim and stride-controller
  std::string source_dir;      // repo root (models/, config/)
  double hang_timeout_s = 0;   // 0: 60 s + 30 x the scenario duration
  std::string command_socket;  // non-empty: stride-controller --command-socket (live commands)
  bool blind = false;          // stride-controller --blind: it walks without the map (same scene,
                               // seed and commands: a fair comparison with the perceptive run)
  std::string hal = "sim";     // "sim" (shared memory) | "ethercat" (see above)
  std::string bus_config;      // ethercat: the bus config (empty: <source_dir>/config/ethercat/anymal_bus.yaml)
  // non-null: polled during the run; once it holds a signal number (interrupt.h) both
  // processes are stopped and the outcome is marked interrupted
  const std::atomic<int>* stop_signal = nullptr;
  double stop_grace_s = 5.0;  // s wall a process gets to exit after SIGTERM
  // non-empty: called from the supervising thread about every 0.1 s wall once the
  // simulator's state is readable (simulated time from the shared memory)
  std::function<void(const RunProgress&)> on_progress;
};

struct ProcessOutcome {
  int pid = 0;
  int exit_code = -1;             // when exited normally
  int signal = 0;                 // when killed by a signal
  bool killed_by_runner = false;  // stopped because the other failed, it hung or the run was interrupted
  std::string injected_fault;     // the scenario fault that killed it, e.g. "faults.kill_sim_at_s"
  bool exited() const { return signal == 0 && exit_code >= 0; }
};

// A fault of the scenario's `faults:` that the runner carried out.
struct InjectedFault {
  std::string fault;         // "faults.kill_controller_at_s" | "faults.kill_sim_at_s"
  std::string process;       // "stride-controller" | "stride-sim"
  double scheduled_s = 0.0;  // s simulated, as the scenario says
  double at_s = 0.0;         // s simulated, when the runner sent SIGKILL
};

struct RunOutcome {
  std::string run_dir;
  bool blind = false;       // the controller ran with --blind (RunOptions::blind)
  std::string hal = "sim";  // RunOptions::hal
  ProcessOutcome sim;
  ProcessOutcome controller;
  bool hang = false;
  int interrupted_by = 0;  // SIGINT / SIGTERM that stopped the run (0: it was not interrupted)
  std::vector<InjectedFault> injected_faults;
  double wall_time_s = 0.0;
  std::string problem;     // human-readable account of what went wrong (empty if nothing)
  std::string source_dir;  // the tree the run used (robot model for the metrics)
};

// Throws config::ConfigError for a bad scenario, a run name or scenario name that is
// not one folder name, an unknown hal, a scenario --hal ethercat cannot run
// (PreflightEthercat), or a run folder that exists and is not a run folder the runner
// made (run_folders.h): then nothing is written or removed. Throws std::runtime_error
// for set-up failures (PrivateNetworkError, before anything is written).
RunOutcome RunScenario(const scenario::Scenario& scenario, const RunOptions& options);

// "20261213-214500": the default name of a run (or a batch) started now.
std::string RunTimestamp();

// Folder of the running executable (for finding the sibling binaries).
std::string ExecutableDir();

}  // namespace stride::runner
