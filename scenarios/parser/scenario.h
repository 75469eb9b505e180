// A scenario: one YAML file in scenarios/ that says everything about a run
// (scene, start pose, duration, simulator options, operator commands, pushes,
// injected faults, pass criteria). Read strictly: unknown keys, missing required
// keys and wrong types are errors naming file:line:column and the key.
// stride (runner) and stride-sim read the file through this one parser, each taking
// its part; stride-controller never reads a scenario: the runner hands it the
// `commands:` timeline as a timeline file of its own (command/command_timeline.h).
#pragma once

#include <array>
#include <optional>
#include <string>
#include <vector>

#include "command/command_timeline.h"
#include "hal/robot_types.h"
#include "hal/shm_transport.h"
#include "scenarios/parser/perturbation_options.h"
#include "scenarios/parser/sensor_options.h"
#include "terrain_scenes/scene_params.h"

namespace stride::scenario {

struct InitialPose {
  std::string keyframe = "stand";    // a keyframe of models/anymal/anymal.xml
  std::array<double, 2> position{};  // m, base x y; z is set so the feet rest on the terrain
  double yaw_deg = 0.0;
};

struct DriveOptions {
  double torque_limit = 80.0;        // N m
  double speed_limit = 7.5;          // rad/s
  double kd_damping = 2.0;           // N m s/rad
  double watchdog_timeout_s = 0.01;  // s
};

// Moves the base kinematically (the simulator sets its pose; the robot does not touch
// the terrain): for perception tests that need a known motion without walking.
struct KinematicBaseMotion {
  double start_s = 0.0;
  double duration_s = 0.0;
  std::array<double, 2> velocity{};  // m/s, world x y
};

struct SimOptions {
  hal::SyncMode mode = hal::SyncMode::kLockstep;  // lockstep | realtime
  double control_period_s = 0.0025;               // s, one controller tick (400 Hz)
  int physics_substeps = 4;                       // physics steps per control period (1.6 kHz)
  DriveOptions drive;
  double controller_timeout_s = 2.0;     // s wall: no command for this long = controller lost
  double startup_timeout_s = 60.0;       // s wall: time the controller may take to attach
  double after_controller_loss_s = 2.0;  // s sim: keep simulating (drives damping) after loss, so it is scored
  std::optional<KinematicBaseMotion> kinematic_base;
  SensorOptions sensors;              // `sensors:`; absent = ideal (exact values, as always)
  PerturbationOptions perturbations;  // `perturbations:`; absent = the robot as modelled
};

// An external force on the base, in world coordinates.
struct Push {
  double start_s = 0.0;
  double duration_s = 0.0;
  std::array<double, 3> force{};  // N
};

// Faults the runner injects (for the fault tests), at simulated times it reads
// from the HAL segment: deterministic points in the run, however slow the machine.
struct Faults {
  std::optional<double> kill_controller_at_s;  // s of simulated time: SIGKILL the controller
  std::optional<double> kill_sim_at_s;         // s of simulated time: SIGKILL the simulator
};

struct Criteria {
  std::optional<double> base_height_target;  // m
  double base_height_tolerance = 0.02;       // m
  double settle_time_s = 3.0;                // s: height/tilt checked from here on
  std::optional<double> max_tilt_deg;        // roll and pitch bound after settling
  double min_base_height = 0.2;              // m, always (a fall ends below)
  bool no_body_contact = true;               // no non-foot geom touches the terrain
  bool no_safety_trips = true;               // the controller's safety layer never latched
  // locomotion (each checked when present):
  // base velocity (heading frame, mean over the trailing window_s) against the `commands`
  // timeline, RMS over t >= settle_time_s except transient_s after each command change
  struct VelocityTracking {
    double max_rms = 0.1;       // m/s, |(vx, vy) - command|
    double max_yaw_rms = 0.15;  // rad/s
    double window_s = 1.0;      // s, averaging window (a few steps: gait-cycle mean)
    double transient_s = 1.5;   // s after a command change that is not scored
  };
  std::optional<VelocityTracking> velocity_tracking;
  // horizontal motion of a foot centre within one stance phase (sim contact flag),
  // from 10 ms after touch-down on
  std::optional<double> max_stance_slip_m;  // m
  // hip-to-foot distance of every leg, throughout: hip = the HFE joint centre (as in
  // foothold::FootholdConfig), foot = the foot sphere centre; thigh + shank fully
  // stretched (knee singularity) is 0.634 m
  std::optional<std::array<double, 2>> hip_foot_distance_m;  // m, [min, max]
  // traversal: the base (its origin, sim ground truth, world xy) must first be inside the
  // goal region at a time t <= by_s; a bound that is absent is open. At least one bound;
  // min < max where both are given.
  struct Reach {
    std::optional<double> x_min, x_max, y_min, y_max;  // m, world
    double by_s = 0.0;                                 // s, (0, duration_s]
    bool Contains(double x, double y) const {
      return (!x_min || x >= *x_min) && (!x_max || x <= *x_max) && (!y_min || y >= *y_min) && (!y_max || y <= *y_max);
    }
  };
  std::optional<Reach> reach;
  // the state estimate against the truth (tools/runner/estimator_metrics.h: the walking
  // ticks from settle_time_s on); each bound checked when given, at least one
  struct Estimator {
    std::optional<double> velocity_rms_max;             // m/s, RMS of |v_est - v_true|
    std::optional<double> roll_pitch_rms_max_deg;       // deg, RMS of the roll and pitch errors
    std::optional<double> drift_max_fraction;           // horizontal position drift / distance walked
    std::optional<double> vertical_drift_max_fraction;  // vertical position drift / distance walked
    std::optional<double> yaw_drift_max_deg_per_m;      // deg of yaw drift per metre walked
  };
  std::optional<Estimator> estimator;
};

// The robot's front depth camera in stride-sim (absent: no depth stream).
struct DepthCameraOptions {
  hal::DepthModel model = hal::DepthModel::kIdeal;  // ideal | stereo_noise | sgbm
  int width = 424, height = 240;                    // px (at most 848 x 480)
  double rate_hz = 15.0;                            // frames per simulated second
  double fovy_deg = 58.0;                           // vertical field of view
  double sigma_disparity_px = 0.08;                 // stereo_noise: disparity noise (1 sigma)
  double random_dropout_probability = 0.0;          // stereo_noise: extra per-pixel dropouts
  // [s] exposure to delivery, in [0, 1 / rate_hz). 0: the frame of the state at its
  // stamp is rendered in the loop and goes out before that state (the loop waits). > 0:
  // it is rendered in a second thread while the physics goes on and goes out with the
  // state max(1, round(latency_s / control_period_s)) periods later, as a real camera's
  // frame arrives after its exposure (sim/depth_render_thread.h); the same frames.
  double latency_s = 0.0;
};

// Where the video camera looks from (sim/video_camera.h). All three follow the base.
//   follow: three-quarter view from behind and to the right, tracking the base
//   side:   from the right (-y), level, tracking the base's x at the start height
//   top:    straight down, +x to the right of the image
enum class VideoView { kFollow, kSide, kTop };

const char* ToString(VideoView view);

struct VideoOptions {
  int width = 640, height = 480;  // px
  double fps = 30.0;              // frames per simulated second
  VideoView view = VideoView::kFollow;
  std::optional<double> distance_m;  // m, camera to the tracked point, (0.5, 20]; absent: the view's own
};

struct Scenario {
  std::string name;  // file stem, e.g. "stand"
  std::string file;  // path it was read from
  std::string description;
  std::uint32_t seed = 1;
  double duration_s = 10.0;
  scenes::SceneParams scene;
  InitialPose initial;
  SimOptions sim;
  std::string controller_config;      // path of the controller YAML, relative to the repo root
  command::CommandTimeline commands;  // the `commands:` section (command/command_timeline.h)
  std::vector<Push> pushes;
  Faults faults;
  Criteria criteria;
  VideoOptions video;
  std::optional<DepthCameraOptions> depth_camera;
};

// Throws config::ConfigError with file:line:key on any problem.
Scenario LoadScenario(const std::string& path);

// The robot MJCF the simulator's scene includes, relative to the repository root:
// `sim.perturbations.robot_model`, else models/anymal/anymal.xml.
std::string SimRobotModel(const Scenario& scenario);

}  // namespace stride::scenario
