#include "sim/sim_session.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>

#include "common/json_file.h"

namespace stride::sim {
namespace {

void WriteSummary(const std::string& path, const SimSummary& s) {
  nlohmann::ordered_json j;
  j["status"] = s.status;
  j["message"] = s.message;
  j["transport"] = s.transport;
  j["sim_time_s"] = s.sim_time_s;
  j["periods"] = s.periods;
  j["commands"] = s.commands;
  j["last_command_s"] = s.last_command_s;
  j["controller_lost_at_s"] = s.controller_lost_at_s;
  j["first_watchdog_damping_s"] = s.first_watchdog_damping_s;
  j["commands_rejected"] = s.commands_rejected;
  j["first_command_rejected_s"] = s.first_command_rejected_s;
  j["link_errors"] = s.link_errors;
  if (s.transport == "ethercat") {
    j["frames"] = s.frames;
    j["watchdog_trips"] = s.watchdog_trips;
  }
  j["video_frames"] = s.video_frames;
  j["depth_frames"] = s.depth_frames;
  j["wall_time_s"] = s.wall_time_s;
  j["body_contacts"] = s.body_contacts;
  common::WriteFileAtomically(path, common::DumpJson(j));
}

// the log's path, after the folder exists
std::string LogPathIn(const std::string& out_dir) {
  std::filesystem::create_directories(out_dir);
  return out_dir + "/sim_log.csv";
}

}  // namespace

WorldOptions WorldOptionsOf(const scenario::Scenario& sc) {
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
  wo.perturbations = sc.sim.perturbations;
  wo.sensor_seed = sc.seed;
  return wo;
}

SimSession::SimSession(const SimRunOptions& o)
    : options_(o), world_(o.scene_path, WorldOptionsOf(o.scenario)), log_(LogPathIn(o.out_dir)) {
  const auto& sc = options_.scenario;
  world_.SetInitialPose(sc.initial);
  if (o.video) {
    video_ = std::make_unique<VideoRecorder>(world_.model(), world_.data(), o.out_dir + "/video.mp4", sc.video);
  }
  if (sc.depth_camera && sc.depth_camera->latency_s > 0.0) {
    depth_thread_ = std::make_unique<DepthRenderThread>(world_.mutable_model(), *sc.depth_camera, sc.seed);
  } else if (sc.depth_camera) {
    depth_camera_ = std::make_unique<DepthCamera>(world_.mutable_model(), *sc.depth_camera, sc.seed);
  }
  server_ = hal::ShmServer::Create(o.shm_name, sc.sim.mode);
  total_periods_ = static_cast<std::uint64_t>(std::llround(sc.duration_s / sc.sim.control_period_s));
  wall_start_ns_ = hal::MonotonicNowNs();
}

void SimSession::PublishDueDepthFrame() {
  if (depth_thread_) {
    const double t = world_.time();
    if (depth_thread_->in_flight() && t + 1e-9 >= depth_delivery_s_) {
      depth_thread_->Wait(depth_header_, depth_pixels_);
      server_->PublishDepthFrame(depth_header_, depth_pixels_.data());
      ++summary_.depth_frames;
    }
    // DepthCamera's schedule: a frame every 1 / rate_hz from t = 0
    if (!depth_thread_->in_flight() && t + 1e-9 >= next_depth_exposure_s_) {
      const auto& camera = *options_.scenario.depth_camera;
      depth_thread_->Start(world_.data());
      next_depth_exposure_s_ += 1.0 / camera.rate_hz;
      depth_delivery_s_ = t + std::max(1.0, std::round(camera.latency_s / period_s())) * period_s();
    }
    return;
  }
  if (!depth_camera_ || !depth_camera_->Due(world_.time())) return;
  depth_camera_->Capture(world_.model(), world_.data(), depth_header_, depth_pixels_);
  server_->PublishDepthFrame(depth_header_, depth_pixels_.data());
  ++summary_.depth_frames;
}

void SimSession::ReportUnstable() {
  summary_.status = "unstable";
  summary_.message = world_.failure();
  std::fprintf(stderr, "stride-sim: %s\n", world_.failure().c_str());
}

void SimSession::RecordPeriod(LogExtras extras) {
  extras.body_contact = world_.BodyContact();
  if (extras.watchdog_joints > 0 && summary_.first_watchdog_damping_s < 0 && summary_.commands > 0) {
    summary_.first_watchdog_damping_s = world_.time();
  }
  hal::RobotState state;
  world_.FillState(state);
  if (extras.body_contact > 0) {
    const char* name = mj_id2name(world_.model(), mjOBJ_BODY, extras.body_contact);
    ++summary_.body_contacts[name ? name : std::to_string(extras.body_contact)];
  }
  log_.Append(world_.time(), state, extras);
  if (video_) video_->MaybeCapture(world_.model(), world_.data());
}

int SimSession::Finish(int exit_code, std::uint64_t periods, bool controller_lost) {
  server_->SignalShutdown();
  summary_.link_errors += server_->errors().wait_errors + server_->errors().post_errors;
  if (controller_lost && exit_code == kExitOk) {
    summary_.status = "controller_lost";
    summary_.message = "controller stopped answering; drives fell back to damping";
    exit_code = kExitControllerLost;
  }
  summary_.sim_time_s = world_.time();
  summary_.periods = periods;
  summary_.wall_time_s = (hal::MonotonicNowNs() - wall_start_ns_) * 1e-9;
  if (video_) {
    summary_.video_frames = video_->frames();
    video_->Finish();
  }
  WriteSummary(options_.out_dir + "/sim_summary.json", summary_);
  return exit_code;
}

}  // namespace stride::sim
