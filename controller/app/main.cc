// stride-controller: the real-time locomotion controller. The same binary runs
// against stride-sim (--hal sim) or the robot's drives (--hal ethercat).
//
// With --command-socket PATH it also serves the local operator command interface
// (controller/command/command_server.h; client: `stride cmd --socket PATH ...`).
//
// SIGINT / SIGTERM during the loop: one safe damping command goes out, the summary is
// written, the command socket removed, exit 0 (an operator stop is a normal end).
//
// --hold-damped: the safety layer starts latched (reason operator_hold): every drive damps
// until the operator's `recover` on the command socket (the systemd unit runs it so).
//
// --hal ethercat --interface IF --bus-config FILE: the drives and the IMU over the raw
// socket EtherCAT master (controller/hal/ethercat; needs CAP_NET_RAW). --check-bus lists
// the slaves, identities and AL states against the bus config and exits (0 match, 1 not).
// With --shm NAME as well (stride run --hal ethercat): stride-sim's side channel for the
// depth frames and the end of the session; lock-step as the segment says
// (hal/ethercat/ethercat_robot.h).
//
// Real time (app/realtime.h): --lock-memory (mlockall, the stack prefaulted), --rt-priority N
// (SCHED_FIFO N for the control thread), --cpu C (the control thread on CPU C, every other
// thread off it and SCHED_OTHER). What is asked for and cannot be had (a value out of range,
// a missing capability or limit) ends the controller with exit 2 before it drives anything.
// In real time the loop is paced by its own absolute clock (app/controller_runtime.h).
//
// Exit codes: 0 the run ended normally; 2 bad input (config, arguments, command socket
// in use, real-time options that cannot be had);
// 3 robot state went stale or the HAL link failed (simulator or drives lost): safe state latched;
// 4 the safety layer was latched at the end of the run (a latch the operator's `recover`
// ended is in controller_summary.json: safety_trips, recoveries; the --hold-damped hold
// not ended is no latch here); 1 any other error.
#include <signal.h>

#include <mujoco/mujoco.h>

#include <CLI/CLI.hpp>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>

#include "app/controller_config.h"
#include "app/controller_runtime.h"
#include "app/realtime.h"
#include "command/command_server.h"
#include "command/command_timeline.h"
#include "config/strict_yaml.h"
#include "hal/ethercat/check_bus.h"
#include "hal/ethercat/ethercat_robot.h"
#include "hal/ethercat/raw_socket_link.h"
#include "hal/robot_interface.h"

namespace {

// set by SIGINT / SIGTERM, read by the loop once per state (no SA_RESTART: waits return)
volatile std::sig_atomic_t g_stop_signal = 0;
extern "C" void OnStopSignal(int signal_number) { g_stop_signal = signal_number; }

void InstallStopHandlers() {
  struct sigaction action {};
  action.sa_handler = OnStopSignal;
  sigemptyset(&action.sa_mask);
  sigaction(SIGINT, &action, nullptr);
  sigaction(SIGTERM, &action, nullptr);
}

constexpr int kExitOk = 0, kExitFailure = 1, kExitBadInput = 2, kExitStaleState = 3, kExitSafetyLatched = 4;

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
void MujocoWarning(const char* message) { std::fprintf(stderr, "stride-controller: MuJoCo warning: %s\n", message); }

}  // namespace

int main(int argc, char** argv) {
  mju_user_warning = MujocoWarning;
  CLI::App app{"stride-controller: ZMP-based locomotion controller (runs on stride-sim or the robot)"};
  std::string config_path, out_dir, root = DefaultRoot();
  stride::hal::HalOptions hal_options;
  stride::app::RealtimeOptions realtime;
  std::string commands_path, command_socket;
  app.add_option("--config", config_path, "controller YAML (config/controller/default.yaml)");
  app.add_option("--hal", hal_options.backend, "HAL backend: sim | ethercat")->capture_default_str();
  app.add_option("--shm", hal_options.shm_name,
                 "sim backend: shared-memory name; ethercat backend: stride-sim's segment as the side channel "
                 "(depth frames, end of the session, lock-step)");
  app.add_option("--out", out_dir, "folder for controller_summary.json");
  app.add_option("--root", root, "folder that model paths in the config are relative to")->capture_default_str();
  app.add_option("--commands", commands_path,
                 "command timeline YAML (a `commands:` list; stride run writes one from the scenario): "
                 "it drives the locomotion pipeline");
  app.add_option("--command-socket", command_socket,
                 "serve operator commands on this Unix socket (mode 0600); the locomotion pipeline "
                 "then runs even without a command timeline");
  bool hold_damped = false;
  app.add_flag("--hold-damped", hold_damped,
               "start in the safe state (every drive damping) and stay there until the operator's "
               "`recover` on the command socket stands the robot up (needs --command-socket)");
  app.add_flag("--lock-memory", realtime.lock_memory,
               "mlockall() and a prefaulted stack before the loop; needs CAP_IPC_LOCK or an unlimited "
               "RLIMIT_MEMLOCK (systemd: LimitMEMLOCK=infinity)");
  app.add_option("--rt-priority", realtime.fifo_priority,
                 "run the control thread SCHED_FIFO at this priority (1-98); needs RLIMIT_RTPRIO >= N "
                 "(systemd: LimitRTPRIO) or CAP_SYS_NICE. Planner, perception and the other threads stay "
                 "SCHED_OTHER");
  app.add_option("--cpu", realtime.cpu,
                 "pin the control thread to this CPU; every other thread runs on the other CPUs");
  bool blind = false;
  app.add_flag("--blind", blind,
               "walk without the map (perception.use_map false): the map is still built and "
               "written, the planner does not see it");
  bool check_config = false;
  app.add_flag("--check-config", check_config,
               "read the whole configuration (every file a run reads, the command timeline and a "
               "--bus-config) and exit: 0 when it is valid, 2 when it is not");
  std::string ethercat_interface, bus_config_path;
  app.add_option("--interface", ethercat_interface, "ethercat backend: the network interface of the bus (e.g. eth1)");
  app.add_option("--bus-config", bus_config_path,
                 "ethercat backend: bus configuration YAML (config/ethercat/anymal_bus.yaml)");
  bool check_bus = false;
  app.add_flag("--check-bus", check_bus,
               "with --hal ethercat: list the slaves on the bus (identities, AL states) against the bus "
               "configuration and exit: 0 when they match, 1 when not");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    // --help prints and ends 0; a malformed command line is bad input
    return app.exit(e) == 0 ? kExitOk : kExitBadInput;
  }
  const bool ethercat = hal_options.backend == "ethercat";
  if (ethercat && !check_config && (ethercat_interface.empty() || bus_config_path.empty())) {
    std::fprintf(stderr, "stride-controller: --hal ethercat needs --interface IFNAME and --bus-config FILE\n");
    return kExitBadInput;
  }
  if (hold_damped && command_socket.empty() && !check_config && !check_bus) {
    std::fprintf(stderr,
                 "stride-controller: --hold-damped needs --command-socket PATH (its `recover` ends the hold)\n");
    return kExitBadInput;
  }
  if (check_bus && !ethercat) {
    std::fprintf(stderr, "stride-controller: --check-bus needs --hal ethercat\n");
    return kExitBadInput;
  }
  if (check_bus) {
    try {
      const auto bus = stride::hal::ethercat::LoadBusConfig(bus_config_path);
      stride::hal::ethercat::RawSocketLink link(ethercat_interface);
      const auto check = stride::hal::ethercat::CheckBus(link, bus);
      std::printf("%s", check.report.c_str());
      return check.ok ? kExitOk : kExitFailure;
    } catch (const stride::config::ConfigError& e) {
      std::fprintf(stderr, "stride-controller: %s\n", e.what());
      return kExitBadInput;
    } catch (const std::exception& e) {
      std::fprintf(stderr, "stride-controller: %s\n", e.what());
      return kExitFailure;
    }
  }
  if (config_path.empty()) {
    std::fprintf(stderr, "stride-controller: --config is required\n");
    return kExitBadInput;
  }
  // before any other thread exists: the threads created from now on get their default
  // scheduling from here (app/realtime.h)
  try {
    if (check_config) {
      stride::app::CheckRealtimeOptions(realtime);
    } else if (realtime.any()) {
      stride::app::PrepareRealtime(realtime);
    }
  } catch (const stride::app::RealtimeError& e) {
    std::fprintf(stderr, "stride-controller: %s\n", e.what());
    return kExitBadInput;
  }
  // from here on SIGINT / SIGTERM only set the stop flag: a stop that comes while the
  // configuration loads or the robot connects is honoured at the first state (damping
  // command, exit 0), never by the default action that kills the process
  InstallStopHandlers();

  stride::app::ControllerConfig config;
  stride::command::CommandTimeline timeline;
  try {
    config = stride::app::LoadControllerConfig(config_path);
    if (blind) config.perception.use_map = false;
    if (!commands_path.empty()) {
      const stride::command::CommandLimits limits = stride::app::CommandLimitsOf(config.locomotion);
      timeline = stride::command::LoadCommandTimelineFile(commands_path, &limits);
    }
  } catch (const stride::config::ConfigError& e) {
    std::fprintf(stderr, "stride-controller: %s\n", e.what());
    return kExitBadInput;
  }
  try {
    const stride::model::RobotModel model(root + "/" + config.model);
    stride::app::CheckAgainstModel(config_path, config, model.DriveTorqueLimit(), model.KeyframeNames());
    if (check_config) {
      // builds what a walking run builds (every config file read the same way), starts nothing
      stride::app::CheckControllerConfiguration(config, model, root, timeline);
      if (!bus_config_path.empty()) {
        stride::hal::ethercat::LoadBusConfig(bus_config_path);
        std::printf("stride-controller: bus configuration %s is valid\n", bus_config_path.c_str());
      }
      std::printf("stride-controller: configuration %s is valid\n", config_path.c_str());
      return kExitOk;
    }
    // the command socket first: a socket in use is bad input, found before anything runs
    std::unique_ptr<stride::command::CommandChannel> channel;
    std::unique_ptr<stride::command::CommandServer> server;
    if (!command_socket.empty()) {
      channel = std::make_unique<stride::command::CommandChannel>();
      try {
        server = std::make_unique<stride::command::CommandServer>(
            command_socket, stride::app::CommandLimitsOf(config.locomotion), config.command_socket, *channel);
      } catch (const stride::command::CommandSocketError& e) {
        std::fprintf(stderr, "stride-controller: %s\n", e.what());
        return kExitBadInput;
      }
    }
    stride::app::ControllerRuntime runtime(config, model, root, std::move(timeline), channel.get());
    if (hold_damped) {
      runtime.loop().HoldDamped();
      std::fprintf(stderr, "stride-controller: holding the drives damped until the operator's `recover`\n");
    }
    if (server) {
      server->Start();
      std::fprintf(stderr, "stride-controller: operator commands on %s\n", command_socket.c_str());
    }
    hal_options.connect_timeout_s = config.hal.connect_timeout_s;
    hal_options.kd_damping = config.safety.kd_damping;
    // memory is locked before the bus comes up: once the drives are in OP their 100 ms
    // watchdog runs, and locking a large process can take longer than that. This thread
    // is the control thread from here on (the bus bring-up runs at its priority too).
    if (realtime.lock_memory) stride::app::LockMemory();
    if (realtime.fifo_priority || realtime.cpu) stride::app::EnterControlThread(realtime);
    if (realtime.any()) {
      const stride::app::ThreadSchedule s = stride::app::CurrentThreadSchedule();
      std::fprintf(stderr, "stride-controller: real time: control thread %s priority %d on CPUs %s; %ld KiB locked\n",
                   stride::app::PolicyName(s.policy), s.priority, stride::app::CpuList(s.cpus).c_str(),
                   stride::app::LockedMemoryKib());
    }
    std::unique_ptr<stride::hal::RobotInterface> robot;
    if (ethercat) {
      stride::hal::ethercat::EthercatOptions options;
      options.lockstep = false;
      options.period_ns = 0;  // the runtime's clock paces the loop, one bus cycle per ReadState
      options.kd_damping = config.safety.kd_damping;
      options.lockstep_frame_timeout_ns = std::llround(config.hal.state_timeout_s * 1e9);
      options.sim_side_channel = hal_options.shm_name;
      options.connect_timeout_s = config.hal.connect_timeout_s;
      robot = stride::hal::ethercat::OpenEthercatRobot(ethercat_interface, bus_config_path, options);
    } else {
      robot = stride::hal::MakeRobotInterface(hal_options);
    }
    const stride::app::RunReport& report = runtime.Run(*robot, &g_stop_signal);
    runtime.Finish();
    int exit_code = kExitOk;
    if (report.end == stride::app::RunEnd::kStopRequested) {
      std::fprintf(stderr, "stride-controller: %s: safe damping command sent, stopping\n",
                   report.stop_signal == SIGINT ? "SIGINT" : "SIGTERM");
    }
    if (report.end == stride::app::RunEnd::kStaleState || report.end == stride::app::RunEnd::kLinkError) {
      exit_code = kExitStaleState;
    }
    stride::command::ServerCounters commands;
    if (server) {
      server->Stop();
      commands = server->counters();
    }
    const auto& safety = runtime.loop().safety();
    // still in the --hold-damped hold at the end: nothing went wrong
    if (exit_code == kExitOk && safety.latched() && safety.reason() != stride::app::SafetyReason::kOperatorHold) {
      std::fprintf(stderr, "stride-controller: safety layer latched during the run: %s\n",
                   stride::app::ToString(safety.reason()));
      exit_code = kExitSafetyLatched;
    }
    runtime.WritePerceptionOutputs(out_dir);
    runtime.WriteLogs(out_dir);
    runtime.WriteSummary(out_dir, *robot, commands);
    if (const auto* bus = dynamic_cast<const stride::hal::ethercat::EthercatRobot*>(robot.get())) {
      const stride::hal::ethercat::EthercatCounters c = bus->ethercat_counters();
      std::fprintf(
          stderr,
          "stride-controller: ethercat: cycles %llu fresh %llu stale %llu; lost %llu late %llu corrupted %llu "
          "wkc %llu slave_not_op %llu link_down %llu link_errors %llu drive_faults %llu\n",
          static_cast<unsigned long long>(c.bus.cycles), static_cast<unsigned long long>(c.bus.fresh_cycles),
          static_cast<unsigned long long>(c.stale_cycles), static_cast<unsigned long long>(c.bus.lost_frames),
          static_cast<unsigned long long>(c.bus.late_frames), static_cast<unsigned long long>(c.bus.corrupted_frames),
          static_cast<unsigned long long>(c.bus.wkc_errors), static_cast<unsigned long long>(c.bus.slave_state_errors),
          static_cast<unsigned long long>(c.bus.link_down), static_cast<unsigned long long>(c.bus.link_errors),
          static_cast<unsigned long long>(c.drive_faults));
    }
    return exit_code;
  } catch (const stride::config::ConfigError& e) {
    std::fprintf(stderr, "stride-controller: %s\n", e.what());
    return kExitBadInput;
  } catch (const stride::app::RealtimeError& e) {
    std::fprintf(stderr, "stride-controller: %s\n", e.what());
    return kExitBadInput;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "stride-controller: %s\n", e.what());
    return kExitFailure;
  }
}
