#include "tools/runner/scenario_runner.h"

#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <ctime>
#include <filesystem>
#include <stdexcept>
#include <thread>
#include <vector>

#include "common/json_writer.h"
#include "hal/shm_transport.h"
#include "terrain_scenes/scene_generator.h"
#include "tools/runner/preflight.h"

namespace stride::runner {
namespace fs = std::filesystem;
namespace {

pid_t Spawn(const std::vector<std::string>& args, const std::string& log_path) {
  std::vector<char*> argv;
  for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  const pid_t pid = fork();
  if (pid < 0) throw std::runtime_error("fork failed");
  if (pid == 0) {
    const int fd = open(log_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (fd >= 0) {
      dup2(fd, STDOUT_FILENO);
      dup2(fd, STDERR_FILENO);
      close(fd);
    }
    execv(argv[0], argv.data());
    _exit(127);
  }
  return pid;
}

void Record(int status, ProcessOutcome& out) {
  if (WIFEXITED(status)) out.exit_code = WEXITSTATUS(status);
  if (WIFSIGNALED(status)) out.signal = WTERMSIG(status);
}

std::string Describe(const char* who, const ProcessOutcome& p) {
  if (p.signal) {
    return std::string(who) + (p.killed_by_runner ? " stopped by the runner" : " crashed") +
           " (signal " + std::to_string(p.signal) + ")";
  }
  return std::string(who) + " exited with code " + std::to_string(p.exit_code);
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
  const fs::path dir = fs::absolute(fs::path(o.results_dir) / sc.name / run);
  PreflightScenario(sc, o.source_dir);  // bad input is found before anything is written
  if (fs::exists(dir)) fs::remove_all(dir);  // a rerun under the same name replaces it
  fs::create_directories(dir);
  outcome.run_dir = dir.string();
  outcome.source_dir = o.source_dir;
  fs::copy_file(sc.file, dir / "scenario.yaml");
  // the controller reads no scenario: it gets the operator's part, the command timeline
  const std::string commands_path = (dir / "commands.yaml").string();
  common::WriteFileAtomically(commands_path, command::FormatCommandTimelineFile(sc.commands));

  scenes::SceneParams scene = sc.scene;
  scene.offscreen_width = std::max(scene.offscreen_width, sc.video.width);
  scene.offscreen_height = std::max(scene.offscreen_height, sc.video.height);
  const std::string scene_path =
      scenes::WriteScene(scene, dir.string(), o.source_dir + "/models/anymal/anymal.xml");

  static std::atomic<int> counter{0};  // stride batch --jobs runs several at once
  const std::string shm = "/stride-" + std::to_string(getpid()) + "-" + std::to_string(++counter);
  hal::UnlinkShm(shm);
  const std::string controller_config = fs::path(sc.controller_config).is_absolute()
                                            ? sc.controller_config
                                            : o.source_dir + "/" + sc.controller_config;

  std::vector<std::string> sim_args = {o.bin_dir + "/stride-sim", "--scenario", sc.file,
                                       "--scene", scene_path, "--shm", shm, "--out", dir.string()};
  if (o.video) sim_args.push_back("--video");
  std::vector<std::string> controller_args = {
      o.bin_dir + "/stride-controller", "--config", controller_config, "--hal", "sim", "--shm",
      shm, "--out", dir.string(), "--root", o.source_dir, "--commands", commands_path};
  if (!o.command_socket.empty()) {
    controller_args.push_back("--command-socket");
    controller_args.push_back(fs::absolute(o.command_socket).string());
  }

  const auto start = std::chrono::steady_clock::now();
  const pid_t sim = Spawn(sim_args, (dir / "sim.log").string());
  const pid_t controller = Spawn(controller_args, (dir / "controller.log").string());
  const double hang_timeout =
      o.hang_timeout_s > 0 ? o.hang_timeout_s : 60.0 + 30.0 * sc.duration_s;
  bool sim_done = false, controller_done = false;
  bool killed_controller = false, killed_sim = false;
  std::chrono::steady_clock::time_point first_exit{};
  std::unique_ptr<hal::ShmObserver> observer;
  double sim_time = -1.0;
  // the survivor gets time to notice and exit by itself: after a clean exit 10 s; after a
  // failure long enough for the sim's controller timeout, then it is stopped
  const double failure_grace_s = sc.sim.controller_timeout_s + 3.0;
  double grace_s = 10.0;

  while (!sim_done || !controller_done) {
    int status = 0;
    if (!sim_done && waitpid(sim, &status, WNOHANG) == sim) {
      Record(status, outcome.sim);
      sim_done = true;
    }
    if (!controller_done && waitpid(controller, &status, WNOHANG) == controller) {
      Record(status, outcome.controller);
      controller_done = true;
    }
    const auto now = std::chrono::steady_clock::now();
    const double elapsed = std::chrono::duration<double>(now - start).count();
    if ((sim_done || controller_done) && first_exit == std::chrono::steady_clock::time_point{}) {
      first_exit = now;
      const ProcessOutcome& first = sim_done ? outcome.sim : outcome.controller;
      if (!(first.exited() && first.exit_code == 0)) grace_s = failure_grace_s;
    }
    // injected faults, at simulated times
    if (!observer && !sim_done) observer = hal::ShmObserver::TryOpen(shm);
    if (observer) {
      const std::int64_t stamp = observer->LatestStateStampNs();
      if (stamp >= 0) sim_time = stamp * 1e-9;
    }
    if (sc.faults.kill_controller_at_s && !killed_controller && !controller_done &&
        sim_time >= *sc.faults.kill_controller_at_s) {
      kill(controller, SIGKILL);
      killed_controller = true;
    }
    if (sc.faults.kill_sim_at_s && !killed_sim && !sim_done && sim_time >= *sc.faults.kill_sim_at_s) {
      kill(sim, SIGKILL);
      killed_sim = true;
    }
    const bool grace_over = first_exit != std::chrono::steady_clock::time_point{} &&
                            std::chrono::duration<double>(now - first_exit).count() > grace_s;
    if (elapsed > hang_timeout || grace_over) {
      outcome.hang = elapsed > hang_timeout;
      if (!sim_done) {
        kill(sim, SIGKILL);
        outcome.sim.killed_by_runner = true;
      }
      if (!controller_done) {
        kill(controller, SIGKILL);
        outcome.controller.killed_by_runner = true;
      }
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  outcome.wall_time_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  hal::UnlinkShm(shm);  // normally the sim did; not when it was killed

  std::vector<std::string> problems;
  if (outcome.hang) problems.push_back("run exceeded " + std::to_string(hang_timeout) + " s (hang)");
  if (!(outcome.sim.exited() && outcome.sim.exit_code == 0) || outcome.sim.killed_by_runner) {
    problems.push_back(Describe("stride-sim", outcome.sim) + " (see sim.log)");
  }
  if (!(outcome.controller.exited() && outcome.controller.exit_code == 0) ||
      outcome.controller.killed_by_runner) {
    problems.push_back(Describe("stride-controller", outcome.controller) + " (see controller.log)");
  }
  for (size_t i = 0; i < problems.size(); ++i) outcome.problem += (i ? "; " : "") + problems[i];
  return outcome;
}

}  // namespace stride::runner
