#include "sim/sim_loop.h"

#include <time.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <optional>
#include <string>

#include "common/json_file.h"
#include "hal/shm_transport.h"
#include "sim/depth_camera.h"
#include "sim/sim_world.h"
#include "sim/state_log.h"
#include "sim/video_recorder.h"

namespace stride::sim {
namespace {

struct Summary {
  std::string status = "completed";
  std::string message;
  double sim_time_s = 0.0;
  std::uint64_t periods = 0;
  std::uint64_t commands = 0;
  double last_command_s = -1.0;
  double controller_lost_at_s = -1.0;
  double first_watchdog_damping_s = -1.0;
  std::uint64_t commands_rejected = 0;  // received commands with an unknown drive mode (damped)
  double first_command_rejected_s = -1.0;
  std::uint64_t link_errors = 0;        // failed waits / signals of the shared-memory link
  int video_frames = 0;
  int depth_frames = 0;
  double wall_time_s = 0.0;
  std::map<std::string, std::uint64_t> body_contacts;  // body name -> control periods
};

void WriteSummary(const std::string& path, const Summary& s) {
  nlohmann::ordered_json j;
  j["status"] = s.status;
  j["message"] = s.message;
  j["sim_time_s"] = s.sim_time_s;
  j["periods"] = s.periods;
  j["commands"] = s.commands;
  j["last_command_s"] = s.last_command_s;
  j["controller_lost_at_s"] = s.controller_lost_at_s;
  j["first_watchdog_damping_s"] = s.first_watchdog_damping_s;
  j["commands_rejected"] = s.commands_rejected;
  j["first_command_rejected_s"] = s.first_command_rejected_s;
  j["link_errors"] = s.link_errors;
  j["video_frames"] = s.video_frames;
  j["depth_frames"] = s.depth_frames;
  j["wall_time_s"] = s.wall_time_s;
  j["body_contacts"] = s.body_contacts;
  common::WriteFileAtomically(path, common::DumpJson(j));
}

void SleepUntil(std::int64_t deadline_ns) {
  timespec ts;
  ts.tv_sec = deadline_ns / 1000000000;
  ts.tv_nsec = deadline_ns % 1000000000;
  while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == EINTR) {
  }
}

}  // namespace

int RunSimulation(const SimRunOptions& o) {
  const auto& sc = o.scenario;
  WorldOptions wo;
  wo.control_period_s = sc.sim.control_period_s;
  wo.physics_substeps = sc.sim.physics_substeps;
  wo.drive.torque_limit = sc.sim.drive.torque_limit;
  wo.drive.speed_limit = sc.sim.drive.speed_limit;
  wo.drive.kd_damping = sc.sim.drive.kd_damping;
  wo.drive.watchdog_timeout_s = sc.sim.drive.watchdog_timeout_s;
  wo.pushes = sc.pushes;
  wo.kinematic_base = sc.sim.kinematic_base;
  wo.sensors = sc.sim.sensors;
  wo.sensor_seed = sc.seed;
  SimWorld world(o.scene_path, wo);
  world.SetInitialPose(sc.initial);

  std::filesystem::create_directories(o.out_dir);
  StateLog log(o.out_dir + "/sim_log.csv");
  std::unique_ptr<VideoRecorder> video;
  if (o.video) {
    video = std::make_unique<VideoRecorder>(world.model(), world.data(), o.out_dir + "/video.mp4", sc.video);
  }
  std::unique_ptr<DepthCamera> depth_camera;
  std::vector<float> depth_pixels;
  hal::DepthFrameHeader depth_header;
  if (sc.depth_camera) {
    depth_camera = std::make_unique<DepthCamera>(world.mutable_model(), *sc.depth_camera, sc.seed);
  }
  const hal::SyncMode mode = sc.sim.mode;
  auto server = hal::ShmServer::Create(o.shm_name, mode);

  Summary summary;
  const std::int64_t wall_start = hal::MonotonicNowNs();
  const double period = sc.sim.control_period_s;
  const auto total_periods = static_cast<std::uint64_t>(std::llround(sc.duration_s / period));
  const std::int64_t controller_timeout_ns = std::llround(sc.sim.controller_timeout_s * 1e9);
  const std::int64_t startup_timeout_ns = std::llround(sc.sim.startup_timeout_s * 1e9);

  // before any command arrives the drives hold damping (the watchdog's state)
  hal::JointCommand command = hal::MakeDampingCommand(0, 0, wo.drive.kd_damping);
  double command_received_s = 0.0;
  bool controller_lost = false;
  std::optional<std::uint64_t> loss_end_period;
  int exit_code = kExitOk;

  hal::RobotState state;
  std::uint64_t period_index = 0;
  const std::int64_t rt_start = hal::MonotonicNowNs();
  while (period_index < total_periods) {
    state.sequence = period_index + 1;
    world.FillMeasuredState(state);
    // a depth frame due now goes out before the state of the same instant
    if (depth_camera && depth_camera->Due(world.time())) {
      depth_camera->Capture(world.model(), world.data(), depth_header, depth_pixels);
      server->PublishDepthFrame(depth_header, depth_pixels.data());
      ++summary.depth_frames;
    }
    server->Heartbeat();
    server->PublishState(state);

    // get the command for this period
    if (!controller_lost) {
      hal::JointCommand incoming;
      bool fresh = false;
      if (mode == hal::SyncMode::kLockstep) {
        // wait in slices: a controller that attached and then stopped beating is lost
        // after controller_timeout_s; one that never attached after startup_timeout_s
        const std::int64_t wait_start = hal::MonotonicNowNs();
        while (true) {
          const hal::WaitResult waited_for = server->WaitForCommand(50000000, incoming);
          fresh = waited_for == hal::WaitResult::kReady;
          if (fresh) break;
          if (waited_for == hal::WaitResult::kError) {
            // the link itself failed: no command can arrive any more
            std::fprintf(stderr, "stride-sim: waiting for a command failed: %s\n",
                         std::strerror(server->errors().last_errno));
            controller_lost = true;
            break;
          }
          const std::int64_t waited = hal::MonotonicNowNs() - wait_start;
          const bool beating = server->ClientHeartbeatAgeNs() <= controller_timeout_ns;
          if (summary.commands > 0 ? (waited > controller_timeout_ns || !beating)
                                   : (waited > startup_timeout_ns ||
                                      (server->client_attached() && !beating))) {
            controller_lost = true;
            break;
          }
        }
      } else {
        SleepUntil(rt_start + std::llround((period_index + 1) * period * 1e9));
        fresh = server->LatestCommand(incoming) && incoming.sequence != command.sequence;
        const std::int64_t limit = summary.commands == 0 ? startup_timeout_ns : controller_timeout_ns;
        if (!fresh && server->ClientHeartbeatAgeNs() > limit &&
            hal::MonotonicNowNs() - wall_start > limit) {
          controller_lost = true;
        }
      }
      if (fresh) {
        if (!hal::HasKnownModes(incoming)) {
          // the drives reject the unknown modes (damping, status kCommandRejected)
          if (summary.commands_rejected++ == 0) {
            summary.first_command_rejected_s = world.time();
            std::fprintf(stderr, "stride-sim: command %llu has an unknown drive mode at t = %.4f s: those drives damp\n",
                         static_cast<unsigned long long>(incoming.sequence), world.time());
          }
        }
        command = incoming;
        command_received_s = world.time();
        summary.last_command_s = world.time();
        ++summary.commands;
      }
      if (controller_lost) {
        summary.controller_lost_at_s = world.time();
        loss_end_period = period_index + static_cast<std::uint64_t>(
                                             std::llround(sc.sim.after_controller_loss_s / period));
        std::fprintf(stderr, "stride-sim: controller lost at t = %.4f s (no command for %.2f s)\n",
                     world.time(), summary.commands == 0 ? sc.sim.startup_timeout_s
                                                         : sc.sim.controller_timeout_s);
      }
    }

    if (world.Step(command, command_received_s) == StepStatus::kUnstable) {
      summary.status = "unstable";
      summary.message = world.failure();
      std::fprintf(stderr, "stride-sim: %s\n", world.failure().c_str());
      exit_code = kExitUnstable;
      break;
    }
    ++period_index;
    if (world.WatchdogJoints() > 0 && summary.first_watchdog_damping_s < 0 &&
        summary.commands > 0) {
      summary.first_watchdog_damping_s = world.time();
    }
    world.FillState(state);
    LogExtras extras;
    extras.command_sequence = command.sequence;
    extras.command_age_s = world.time() - command_received_s;
    extras.watchdog_joints = world.WatchdogJoints();
    extras.body_contact = world.BodyContact();
    if (extras.body_contact > 0) {
      const char* name = mj_id2name(world.model(), mjOBJ_BODY, extras.body_contact);
      ++summary.body_contacts[name ? name : std::to_string(extras.body_contact)];
    }
    extras.controller_lost = controller_lost;
    log.Append(world.time(), state, extras);
    if (video) video->MaybeCapture(world.model(), world.data());
    if (loss_end_period && period_index >= *loss_end_period) break;
  }

  server->SignalShutdown();
  summary.link_errors = server->errors().wait_errors + server->errors().post_errors;
  if (controller_lost && exit_code == kExitOk) {
    summary.status = "controller_lost";
    summary.message = "controller stopped answering; drives fell back to damping";
    exit_code = kExitControllerLost;
  }
  summary.sim_time_s = world.time();
  summary.periods = period_index;
  summary.wall_time_s = (hal::MonotonicNowNs() - wall_start) * 1e-9;
  if (video) {
    summary.video_frames = video->frames();
    video->Finish();
  }
  WriteSummary(o.out_dir + "/sim_summary.json", summary);
  return exit_code;
}

}  // namespace stride::sim
