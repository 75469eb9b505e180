#include "tools/runner/scenario_runner.h"

#include <fcntl.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <ctime>
#include <filesystem>
#include <memory>
#include <optional>
#include <stdexcept>
#include <thread>
#include <vector>

#include "common/json_file.h"
#include "config/strict_yaml.h"
#include "hal/shm_transport.h"
#include "terrain_scenes/scene_generator.h"
#include "tools/runner/interrupt.h"
#include "tools/runner/preflight.h"
#include "tools/runner/private_network.h"
#include "tools/runner/run_folders.h"

namespace stride::runner {
namespace fs = std::filesystem;
namespace {

using Clock = std::chrono::steady_clock;

double SecondsSince(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

// Starts `args` in its own process group with stdout and stderr in `log_path` (and in
// `network` when given). The child gets SIGTERM when the thread that started it ends
// (the runner died).
pid_t Spawn(const std::vector<std::string>& args, const std::string& log_path, const PrivateNetwork* network) {
  std::vector<char*> argv;
  for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  const pid_t parent = getpid();
  const pid_t pid = fork();
  if (pid < 0) throw std::runtime_error("fork failed");
  if (pid == 0) {
    // only async-signal-safe calls between fork and exec (stride batch has threads)
    setpgid(0, 0);
    prctl(PR_SET_PDEATHSIG, SIGTERM);
    if (getppid() != parent) _exit(127);  // the runner is already gone
    if (network && !network->EnterInChild()) _exit(126);
    const int fd = open(log_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (fd >= 0) {
      dup2(fd, STDOUT_FILENO);
      dup2(fd, STDERR_FILENO);
      close(fd);
    }
    execv(argv[0], argv.data());
    _exit(127);
  }
  setpgid(pid, pid);  // also here, so the group exists before the first signal (one of the two wins)
  return pid;
}

// One child process of the run and what became of it.
class Child {
 public:
  Child(pid_t pid, ProcessOutcome& outcome) : pid_(pid), outcome_(outcome) { outcome_.pid = pid; }

  // Reaps the process if it has ended; true once it has.
  bool Poll() {
    int status = 0;
    if (!done_ && waitpid(pid_, &status, WNOHANG) == pid_) Record(status);
    return done_;
  }
  // To its process group (anything it started goes too); a no-op once it was reaped,
  // so a recycled pid is never hit.
  void Signal(int signal_number) {
    if (done_) return;
    if (kill(-pid_, signal_number) != 0) kill(pid_, signal_number);
  }
  // The runner stops it: SIGTERM, then SIGKILL after `grace_s`; returns once it is reaped.
  void Stop(double grace_s) {
    if (Poll()) return;
    outcome_.killed_by_runner = true;
    Signal(SIGTERM);
    const auto sent = Clock::now();
    while (!Poll() && SecondsSince(sent) < grace_s) std::this_thread::sleep_for(std::chrono::milliseconds(2));
    if (done_) return;
    Signal(SIGKILL);
    int status = 0;
    if (waitpid(pid_, &status, 0) == pid_) Record(status);
  }
  // The scenario's fault: SIGKILL to the process itself, reported as injected.
  void InjectKill(const std::string& fault) {
    if (done_) return;
    outcome_.injected_fault = fault;
    kill(pid_, SIGKILL);
  }
  bool done() const { return done_; }

 private:
  void Record(int status) {
    if (WIFEXITED(status)) outcome_.exit_code = WEXITSTATUS(status);
    if (WIFSIGNALED(status)) outcome_.signal = WTERMSIG(status);
    done_ = true;
  }

  pid_t pid_;
  ProcessOutcome& outcome_;
  bool done_ = false;
};

// Stops the children in the order given (the controller first), each with Child::Stop.
void StopInOrder(std::initializer_list<Child*> children, double grace_s) {
  for (Child* child : children) child->Stop(grace_s);
}

bool Clean(const ProcessOutcome& p) { return p.exited() && p.exit_code == 0 && !p.killed_by_runner; }

std::string Describe(const char* who, const ProcessOutcome& p) {
  const std::string name = who;
  if (!p.injected_fault.empty()) {
    return name + " killed by the injected fault " + p.injected_fault + " (" + SignalName(p.signal) + ")";
  }
  const std::string how = p.signal ? SignalName(p.signal) : "exited with code " + std::to_string(p.exit_code);
  if (p.killed_by_runner) return name + " stopped by the runner (" + how + ")";
  if (p.signal) return name + " crashed (" + how + ")";
  return name + " " + how;
}

}  // namespace

std::string RunTimestamp() {
  const std::time_t now = std::time(nullptr);
  std::tm local{};
  localtime_r(&now, &local);  // stride batch runs scenarios from several threads
  char buf[32];
  std::strftime(buf, sizeof(buf), "%Y%m%d-%H%M%S", &local);
  return buf;
}

std::string ExecutableDir() { return fs::canonical("/proc/self/exe").parent_path().string(); }

RunOutcome RunScenario(const scenario::Scenario& sc, const RunOptions& o) {
  RunOutcome outcome;
  const std::string run = o.run_name.empty() ? RunTimestamp() : o.run_name;
  // both are folder names under the results folder: checked before anything is touched
  CheckFolderName("--run", run);
  CheckFolderName("scenario file name", sc.name);
  PreflightScenario(sc, o.source_dir);  // bad input is found before anything is written
  const bool ethercat = o.hal == "ethercat";
  if (!ethercat && o.hal != "sim") throw config::ConfigError("--hal '" + o.hal + "' is not one of: sim, ethercat");
  const std::string bus_config =
      o.bus_config.empty() ? o.source_dir + "/config/ethercat/anymal_bus.yaml" : fs::absolute(o.bus_config).string();
  std::unique_ptr<PrivateNetwork> network;
  if (ethercat) {
    PreflightEthercat(sc, o.source_dir, bus_config);
    network = std::make_unique<PrivateNetwork>();
  }
  const fs::path dir =
      CreateRunFolder(o.results_dir, (fs::path(o.results_dir) / sc.name / run).string(), FolderKind::kRun);
  outcome.run_dir = dir.string();
  outcome.source_dir = o.source_dir;
  fs::copy_file(sc.file, dir / "scenario.yaml");
  auto stop_requested = [&o] { return o.stop_signal ? o.stop_signal->load() : 0; };
  if (const int signal_number = stop_requested()) {  // before anything started
    outcome.interrupted_by = signal_number;
    outcome.problem = "interrupted by " + SignalName(signal_number) + " before the processes started";
    return outcome;
  }
  // the controller reads no scenario: it gets the operator's part, the command timeline
  const std::string commands_path = (dir / "commands.yaml").string();
  common::WriteFileAtomically(commands_path, command::FormatCommandTimelineFile(sc.commands));

  scenes::SceneParams scene = sc.scene;
  scene.offscreen_width = std::max(scene.offscreen_width, sc.video.width);
  scene.offscreen_height = std::max(scene.offscreen_height, sc.video.height);
  // the simulator's robot: the controller's model file unless the scenario gives another
  const std::string scene_path =
      scenes::WriteScene(scene, dir.string(), o.source_dir + "/" + scenario::SimRobotModel(sc));

  // unpredictable and created exclusively by the sim: no other user can plant a segment
  // for the controller to attach to (hal/shm_transport.h)
  const std::string shm = hal::MakeShmName();
  const std::string controller_config =
      fs::path(sc.controller_config).is_absolute() ? sc.controller_config : o.source_dir + "/" + sc.controller_config;

  std::vector<std::string> sim_args = {
      o.bin_dir + "/stride-sim", "--scenario", sc.file, "--scene", scene_path, "--shm", shm, "--out", dir.string()};
  if (o.video) sim_args.push_back("--video");
  std::vector<std::string> controller_args = {o.bin_dir + "/stride-controller",
                                              "--config",
                                              controller_config,
                                              "--hal",
                                              o.hal,
                                              "--shm",
                                              shm,
                                              "--out",
                                              dir.string(),
                                              "--root",
                                              o.source_dir,
                                              "--commands",
                                              commands_path};
  if (ethercat) {
    sim_args.insert(sim_args.end(), {"--ethercat", kSlaveInterface, "--bus-config", bus_config});
    controller_args.insert(controller_args.end(), {"--interface", kMasterInterface, "--bus-config", bus_config});
  }
  if (!o.command_socket.empty()) {
    controller_args.push_back("--command-socket");
    controller_args.push_back(fs::absolute(o.command_socket).string());
  }
  if (o.blind) controller_args.push_back("--blind");
  outcome.blind = o.blind;
  outcome.hal = o.hal;
  nlohmann::ordered_json run_record;
  run_record["hal"] = o.hal;
  run_record["blind"] = o.blind;
  run_record["video"] = o.video;
  run_record["controller_args"] = controller_args;
  run_record["sim_args"] = sim_args;
  common::WriteFileAtomically((dir / "run.json").string(), common::DumpJson(run_record));

  const auto start = Clock::now();
  Child sim(Spawn(sim_args, (dir / "sim.log").string(), network.get()), outcome.sim);
  Child controller(Spawn(controller_args, (dir / "controller.log").string(), network.get()), outcome.controller);
  const double hang_timeout = o.hang_timeout_s > 0 ? o.hang_timeout_s : 60.0 + 30.0 * sc.duration_s;
  std::optional<Clock::time_point> first_exit;
  std::unique_ptr<hal::ShmObserver> observer;
  double sim_time = -1.0;
  double last_progress_s = -1.0;
  // the survivor gets time to notice and exit by itself: after a clean exit 10 s; after a
  // failure long enough for the sim's controller timeout and the simulated time after
  // the loss, then it is stopped
  const double failure_grace_s = sc.sim.controller_timeout_s + sc.sim.after_controller_loss_s + 3.0;
  double grace_s = 10.0;
  auto inject = [&](const std::optional<double>& at_s, const char* fault, const char* process, Child& child) {
    if (!at_s || child.done() || sim_time < *at_s) return;
    for (const auto& f : outcome.injected_faults) {
      if (f.fault == fault) return;
    }
    child.InjectKill(fault);
    outcome.injected_faults.push_back({fault, process, *at_s, sim_time});
  };

  while (true) {
    const bool sim_done = sim.Poll(), controller_done = controller.Poll();
    if (sim_done && controller_done) break;
    if (!first_exit && (sim.done() || controller.done())) {
      first_exit = Clock::now();
      const ProcessOutcome& first = sim.done() ? outcome.sim : outcome.controller;
      if (!(first.exited() && first.exit_code == 0)) grace_s = failure_grace_s;
    }
    if (const int signal_number = stop_requested()) {
      outcome.interrupted_by = signal_number;
      StopInOrder({&controller, &sim}, o.stop_grace_s);
      break;
    }
    // injected faults, at simulated times
    if (!observer && !sim.done()) observer = hal::ShmObserver::TryOpen(shm);
    if (observer) {
      const std::int64_t stamp = observer->LatestStateStampNs();
      if (stamp >= 0) sim_time = stamp * 1e-9;
    }
    if (o.on_progress && sim_time >= 0 && SecondsSince(start) - last_progress_s >= 0.1) {
      last_progress_s = SecondsSince(start);
      o.on_progress({sim_time, sc.duration_s, last_progress_s});
    }
    inject(sc.faults.kill_controller_at_s, "faults.kill_controller_at_s", "stride-controller", controller);
    inject(sc.faults.kill_sim_at_s, "faults.kill_sim_at_s", "stride-sim", sim);
    const double elapsed = SecondsSince(start);
    if (elapsed > hang_timeout || (first_exit && SecondsSince(*first_exit) > grace_s)) {
      outcome.hang = elapsed > hang_timeout;
      StopInOrder({&controller, &sim}, o.stop_grace_s);
      break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  outcome.wall_time_s = SecondsSince(start);
  hal::UnlinkShm(shm);  // normally the sim did; not when it was killed

  std::vector<std::string> problems;
  if (outcome.interrupted_by) problems.push_back("interrupted by " + SignalName(outcome.interrupted_by));
  if (outcome.hang) problems.push_back("run exceeded " + std::to_string(hang_timeout) + " s (hang)");
  if (!Clean(outcome.sim)) problems.push_back(Describe("stride-sim", outcome.sim) + " (see sim.log)");
  if (!Clean(outcome.controller)) {
    problems.push_back(Describe("stride-controller", outcome.controller) + " (see controller.log)");
  }
  for (size_t i = 0; i < problems.size(); ++i) outcome.problem += (i ? "; " : "") + problems[i];
  return outcome;
}

}  // namespace stride::runner
