// What stride-sim's two serving loops share (sim_loop.h: the HAL over shared memory;
// ethercat_loop.h: the robot as EtherCAT slaves): the world set up from the scenario,
// the shared-memory segment, the state log, the video, the depth camera and the
// summary (sim_summary.json). Not real-time code: it is the simulator's.
#pragma once

#include <map>
#include <memory>
#include <string>
#include <vector>

#include "hal/ethercat/bus_config.h"
#include "hal/shm_transport.h"
#include "scenarios/parser/scenario.h"
#include "sim/depth_camera.h"
#include "sim/depth_render_thread.h"
#include "sim/sim_world.h"
#include "sim/state_log.h"
#include "sim/video_recorder.h"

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
  // non-empty: serve the robot as EtherCAT slaves on this network interface
  // (ethercat_loop.h), laid out as `bus_config` says
  std::string ethercat_interface;
  hal::ethercat::BusConfig bus_config;
};

// sim_summary.json, the simulator's own account of the run.
struct SimSummary {
  std::string status = "completed";  // completed | controller_lost | unstable
  std::string message;
  std::string transport = "shm";  // shm | ethercat
  double sim_time_s = 0.0;
  std::uint64_t periods = 0;
  std::uint64_t commands = 0;  // commands received (EtherCAT: cyclic frames)
  double last_command_s = -1.0;
  double controller_lost_at_s = -1.0;
  double first_watchdog_damping_s = -1.0;
  std::uint64_t commands_rejected = 0;  // commands with an unknown drive mode (damped)
  double first_command_rejected_s = -1.0;
  std::uint64_t link_errors = 0;     // failed waits / signals (shm), failed sends / receives (EtherCAT)
  std::uint64_t frames = 0;          // EtherCAT: frames served (cyclic and bring-up)
  std::uint64_t watchdog_trips = 0;  // EtherCAT: sync-manager watchdog trips over all slaves
  int video_frames = 0;
  int depth_frames = 0;
  double wall_time_s = 0.0;
  std::map<std::string, std::uint64_t> body_contacts;  // body name -> control periods
};

class SimSession {
 public:
  // Loads the scene into the world at the scenario's initial pose, creates the output
  // folder, the log, the video and the depth camera, and the shared-memory segment
  // (in the scenario's sync mode). Throws std::runtime_error / hal::HalError.
  explicit SimSession(const SimRunOptions& options);

  SimWorld& world() { return world_; }
  hal::ShmServer& server() { return *server_; }
  SimSummary& summary() { return summary_; }
  const scenario::Scenario& scenario() const { return options_.scenario; }
  std::uint64_t total_periods() const { return total_periods_; }
  double period_s() const { return options_.scenario.sim.control_period_s; }

  // Publishes the depth frames due at the world's time: call before the state of the
  // same instant goes out. Without latency the frame exposed now is rendered here; with
  // depth_camera.latency_s the frame exposed max(1, round(latency_s / period)) periods
  // ago goes out now (waiting for its render thread only if it is not done yet) and the
  // frame exposed now starts rendering in the thread (sim/depth_render_thread.h).
  void PublishDueDepthFrame();
  // Records a step that MuJoCo reported unstable (summary, message on stderr).
  void ReportUnstable();
  // After a period: the log row (ground truth, `extras` with the body contact filled
  // in), body contacts, first watchdog damping, the video frame.
  void RecordPeriod(LogExtras extras);
  // Ends the session (the segment's shutdown flag), writes sim_summary.json (with
  // `periods`, the times, the segment's link errors added and a lost controller's
  // status) and finishes the video; returns `exit_code`, or kExitControllerLost when the
  // controller was lost and nothing worse happened.
  int Finish(int exit_code, std::uint64_t periods, bool controller_lost);

 private:
  SimRunOptions options_;
  SimWorld world_;
  StateLog log_;
  std::unique_ptr<VideoRecorder> video_;
  std::unique_ptr<DepthCamera> depth_camera_;        // latency 0: rendered in the loop
  std::unique_ptr<DepthRenderThread> depth_thread_;  // latency > 0
  double next_depth_exposure_s_ = 0.0;               // [s] sim time (depth_thread_'s schedule)
  double depth_delivery_s_ = 0.0;                    // [s] when the frame in flight goes out
  std::vector<float> depth_pixels_;
  hal::DepthFrameHeader depth_header_;
  std::unique_ptr<hal::ShmServer> server_;
  SimSummary summary_;
  std::uint64_t total_periods_ = 0;
  std::int64_t wall_start_ns_ = 0;
};

// The world's options from the scenario's `sim:` section, pushes and seed.
WorldOptions WorldOptionsOf(const scenario::Scenario& scenario);

}  // namespace stride::sim
