// stride-controller: the real-time locomotion controller. The same binary runs
// against stride-sim (--hal sim) or the robot's drives (--hal ethercat).
//
// With --command-socket PATH it also serves the local operator command interface
// (controller/app/command_server.h; client: `stride cmd --socket PATH ...`).
//
// SIGINT / SIGTERM during the loop: one safe damping command goes out, the summary is
// written, the command socket removed, exit 0 (an operator stop is a normal end).
//
// Exit codes: 0 the run ended normally; 2 bad input (config, arguments, command socket
// in use);
// 3 robot state went stale (simulator or drives lost): safe state latched;
// 4 the safety layer latched during the run; 1 any other error.
#include <signal.h>
#include <sys/mman.h>

#include <mujoco/mujoco.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <vector>

#include "app/command_server.h"
#include "app/control_loop.h"
#include "app/controller_config.h"
#include "app/perception_pipeline.h"
#include "common/json_writer.h"
#include "config/strict_yaml.h"
#include "hal/robot_interface.h"
#include "tools/scenario/scenario.h"

namespace {

// set by SIGINT / SIGTERM, read by the loop once per state (no SA_RESTART: waits return)
volatile sig_atomic_t g_stop_signal = 0;
extern "C" void OnStopSignal(int signal_number) { g_stop_signal = signal_number; }

void InstallStopHandlers() {
  struct sigaction action {};
  action.sa_handler = OnStopSignal;
  sigemptyset(&action.sa_mask);
  sigaction(SIGINT, &action, nullptr);
  sigaction(SIGTERM, &action, nullptr);
}

constexpr int kExitOk = 0, kExitFailure = 1, kExitBadInput = 2, kExitStaleState = 3,
              kExitSafetyLatched = 4;

struct RunReport {
  std::string exit_reason;
  std::uint64_t depth_frames_late = 0;
  std::uint64_t commands_accepted = 0, commands_rejected = 0;  // command socket
  std::vector<double> tick_us;
};

void WriteSummary(const std::string& dir, const stride::app::ControlLoop& loop,
                  const stride::app::PerceptionPipeline& perception,
                  const stride::hal::RobotInterface& robot, const RunReport& report) {
  if (dir.empty()) return;
  std::filesystem::create_directories(dir);
  std::vector<double> t = report.tick_us;
  std::sort(t.begin(), t.end());
  const auto& c = loop.safety().counters();
  const auto& p = perception.stats();
  stride::common::JsonObject j;
  j.Add("exit_reason", report.exit_reason)
      .Add("ticks", loop.stats().ticks)
      .Add("safety_latched", loop.safety().latched())
      .Add("safety_reason", stride::app::ToString(loop.safety().reason()))
      .Add("safety_trips", c.trips)
      .Add("torque_clamps", c.torque_clamps)
      .Add("position_clamps", c.position_clamps)
      .Add("stamp_jumps", loop.stats().stamp_jumps)
      .Add("tick_median_us", t.empty() ? 0.0 : t[t.size() / 2])
      .Add("tick_max_us", t.empty() ? 0.0 : t.back())
      .Add("depth_frames_fused", p.frames_fused)
      .Add("depth_frames_rejected", p.frames_rejected)
      .Add("depth_frames_dropped", robot.depth_frames_dropped())
      .Add("depth_frames_late", report.depth_frames_late)
      .Add("map_processings", p.frames_processed)
      .Add("map_observed_cells", p.last_observed_cells)
      .Add("map_safe_cells", p.last_safe_cells);
  if (const auto* l = loop.locomotion()) {
    std::vector<double> w = l->wbc_us(), pc = l->planner_stats().cycle_ms;
    std::sort(w.begin(), w.end());
    std::sort(pc.begin(), pc.end());
    j.Add("locomotion_started", l->started())
        .Add("gait_mode_at_end", stride::app::ToString(l->scheduler().mode()))
        .Add("wbc_solves", l->stats().wbc_solves)
        .Add("wbc_relaxed", l->stats().wbc_relaxed)
        .Add("wbc_failed", l->stats().wbc_failed)
        .Add("wbc_median_us", w.empty() ? 0.0 : w[w.size() / 2])
        .Add("wbc_max_us", w.empty() ? 0.0 : w.back())
        .Add("plans_received", l->stats().plans_received)
        .Add("planner_cycles", l->planner_stats().cycles)
        .Add("planner_sqp_failures", l->planner_stats().sqp_failures)
        .Add("planner_cycle_median_ms", pc.empty() ? 0.0 : pc[pc.size() / 2])
        .Add("planner_cycle_max_ms", pc.empty() ? 0.0 : pc.back())
        .Add("live_commands_applied", l->live_commands_applied())
        .Add("socket_commands_accepted", report.commands_accepted)
        .Add("socket_commands_rejected", report.commands_rejected);
  }
  stride::common::WriteFileAtomically(dir + "/controller_summary.json", j.Dump() + "\n");
}

}  // namespace

// An installed controller (cmake --install, tools/deploy.sh) finds its models and
// configuration in <prefix>/share/stride beside <prefix>/bin; a build-tree binary uses
// the source tree it was built from.
std::string DefaultRoot() {
  std::error_code error;
  const auto exe = std::filesystem::canonical("/proc/self/exe", error);
  if (!error) {
    const auto installed = exe.parent_path().parent_path() / "share" / "stride";
    if (std::filesystem::exists(installed / "models" / "anymal" / "anymal.xml")) return installed.string();
  }
  return STRIDE_SOURCE_DIR;
}

// MuJoCo's warnings go to stderr (the process log), not to MUJOCO_LOG.TXT in the cwd
void MujocoWarning(const char* message) {
  std::fprintf(stderr, "stride-controller: MuJoCo warning: %s\n", message);
}

int main(int argc, char** argv) {
  mju_user_warning = MujocoWarning;
  CLI::App app{"stride-controller: ZMP-based locomotion controller (runs on stride-sim or the robot)"};
  std::string config_path, out_dir, root = DefaultRoot();
  stride::hal::HalOptions hal_options;
  bool lock_memory = false;
  std::string scenario_path, command_socket;
  app.add_option("--config", config_path, "controller YAML (config/controller/default.yaml)")->required();
  app.add_option("--hal", hal_options.backend, "HAL backend: sim | ethercat")->capture_default_str();
  app.add_option("--shm", hal_options.shm_name, "sim backend: shared-memory name");
  app.add_option("--out", out_dir, "folder for controller_summary.json");
  app.add_option("--root", root, "folder that model paths in the config are relative to")->capture_default_str();
  app.add_option("--scenario", scenario_path,
                 "scenario YAML: its `commands` timeline drives the locomotion pipeline");
  app.add_option("--command-socket", command_socket,
                 "serve operator commands on this Unix socket (mode 0600); the locomotion pipeline "
                 "then runs even without a scenario timeline");
  app.add_flag("--lock-memory", lock_memory, "mlockall() before the loop (for real-time runs)");
  bool check_config = false;
  app.add_flag("--check-config", check_config,
               "read the whole configuration (every file a run reads, and the scenario's commands) "
               "and exit: 0 when it is valid, 2 when it is not");
  CLI11_PARSE(app, argc, argv);

  stride::app::ControllerConfig config;
  try {
    config = stride::app::LoadControllerConfig(config_path);
  } catch (const stride::config::ConfigError& e) {
    std::fprintf(stderr, "stride-controller: %s\n", e.what());
    return kExitBadInput;
  }
  try {
    const stride::model::RobotModel model(root + "/" + config.model);
    std::vector<stride::app::OperatorCommand> commands;
    bool planner_thread = true;  // real time: the planner runs in its own thread
    if (!scenario_path.empty()) {
      const auto sc = stride::scenario::LoadScenario(scenario_path);
      for (const auto& c : sc.commands) {
        commands.push_back({c.t, c.behavior == "walk", c.gait, c.velocity});
      }
      planner_thread = sc.sim.mode == "realtime";
    }
    if (check_config) {
      // builds what a walking run builds (every config file read the same way), starts nothing
      const stride::app::ControlLoop check(config, model, root, commands, nullptr);
      stride::perception::LoadPerceptionConfigFile(root + "/" + config.perception.config);
      std::printf("stride-controller: configuration %s is valid\n", config_path.c_str());
      return kExitOk;
    }
    // the command socket first: a socket in use is bad input, found before anything runs
    std::unique_ptr<stride::app::CommandChannel> channel;
    std::unique_ptr<stride::app::CommandServer> server;
    if (!command_socket.empty()) {
      channel = std::make_unique<stride::app::CommandChannel>();
      try {
        server = std::make_unique<stride::app::CommandServer>(command_socket, config.locomotion, *channel);
      } catch (const stride::app::CommandSocketError& e) {
        std::fprintf(stderr, "stride-controller: %s\n", e.what());
        return kExitBadInput;
      }
    }
    std::unique_ptr<stride::app::ControlLoop> loop_owner =
        commands.empty() && !channel
            ? std::make_unique<stride::app::ControlLoop>(config, model)
            : std::make_unique<stride::app::ControlLoop>(config, model, root, commands, channel.get());
    stride::app::ControlLoop& loop = *loop_owner;
    stride::app::LocomotionController* locomotion = loop.locomotion();
    if (locomotion && planner_thread) locomotion->StartPlannerThread();
    if (server) {
      server->Start();
      std::fprintf(stderr, "stride-controller: operator commands on %s\n", command_socket.c_str());
    }
    stride::app::PerceptionPipeline perception(
        stride::perception::LoadPerceptionConfigFile(root + "/" + config.perception.config),
        config.perception.process_every_n_frames, config.perception.map_forward_offset_m, model);
    std::vector<float> depth_pixels(stride::hal::kMaxDepthPixels);
    stride::hal::DepthFrameHeader depth_header;
    hal_options.connect_timeout_s = config.hal.connect_timeout_s;
    auto robot = stride::hal::MakeRobotInterface(hal_options);
    if (lock_memory && mlockall(MCL_CURRENT | MCL_FUTURE) != 0) {
      std::fprintf(stderr, "stride-controller: warning: mlockall failed (run as root or raise RLIMIT_MEMLOCK)\n");
    }
    RunReport report;
    report.tick_us.reserve(1 << 20);
    const auto timeout_ns = static_cast<std::int64_t>(config.hal.state_timeout_s * 1e9);
    stride::hal::RobotState state;
    stride::hal::JointCommand command;
    int exit_code = kExitOk;
    InstallStopHandlers();
    while (true) {
      const stride::hal::HalStatus status = robot->ReadState(state, timeout_ns);
      if (const int signal_number = g_stop_signal) {
        robot->WriteCommand(stride::hal::MakeDampingCommand(command.sequence + 1, state.sequence,
                                                            config.safety.kd_damping));
        std::fprintf(stderr, "stride-controller: %s: safe damping command sent, stopping\n",
                     signal_number == SIGINT ? "SIGINT" : "SIGTERM");
        report.exit_reason = signal_number == SIGINT ? "sigint" : "sigterm";
        break;
      }
      if (status == stride::hal::HalStatus::kShutdown) {
        report.exit_reason = "robot_shutdown";
        break;
      }
      if (status == stride::hal::HalStatus::kTimeout) {
        loop.ReportStaleState();
        robot->WriteCommand(stride::hal::MakeDampingCommand(command.sequence + 1, state.sequence,
                                                            config.safety.kd_damping));
        std::fprintf(stderr,
                     "stride-controller: no robot state for %.2f s (last state sequence %llu): "
                     "simulator or drives lost; latched safe damping mode\n",
                     config.hal.state_timeout_s, static_cast<unsigned long long>(state.sequence));
        report.exit_reason = "stale_state";
        exit_code = kExitStaleState;
        break;
      }
      const std::int64_t t0 = stride::hal::MonotonicNowNs();
      loop.Tick(state, command);
      robot->WriteCommand(command);
      if (report.tick_us.size() < report.tick_us.capacity()) {
        report.tick_us.push_back((stride::hal::MonotonicNowNs() - t0) * 1e-3);
      }
      // lock-step: the planner cycle that is due runs here, after the command went out
      if (locomotion && !planner_thread) locomotion->RunPlanner();
      // perception after the command went out (lock-step: deterministic, off the tick)
      if (robot->ReadDepthFrame(depth_header, depth_pixels.data())) {
        // a frame older than two control periods is late (it is still fused: the map
        // takes each frame at its own pose); late frames are counted
        if (state.stamp_ns - depth_header.stamp_ns > 2 * std::llround(1e9 / config.control_rate_hz)) {
          ++report.depth_frames_late;
        }
        stride::model::Vector12 q;
        for (int j = 0; j < stride::hal::kNumJoints; ++j) q[j] = state.q[j];
        perception.OnDepthFrame(depth_header, depth_pixels.data(), loop.base(), q);
      }
    }
    if (locomotion) locomotion->StopPlannerThread();
    if (server) {
      server->Stop();
      report.commands_accepted = server->accepted();
      report.commands_rejected = server->rejected();
    }
    if (exit_code == kExitOk && loop.safety().latched()) {
      std::fprintf(stderr, "stride-controller: safety layer latched during the run: %s\n",
                   stride::app::ToString(loop.safety().reason()));
      exit_code = kExitSafetyLatched;
    }
    if (!out_dir.empty() && config.perception.write_outputs && perception.stats().frames_fused > 0) {
      perception.ProcessNow();
      stride::app::WritePerceptionOutputs(perception, out_dir);
    }
    WriteSummary(out_dir, loop, perception, *robot, report);
    return exit_code;
  } catch (const stride::config::ConfigError& e) {
    std::fprintf(stderr, "stride-controller: %s\n", e.what());
    return kExitBadInput;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "stride-controller: %s\n", e.what());
    return kExitFailure;
  }
}
