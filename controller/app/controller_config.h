// stride-controller's configuration (config/controller/*.yaml), read strictly:
// every key below is required, unknown keys are errors (file:line and key), every
// number is checked against the range in its comment. The defaults equal
// config/controller/default.yaml (a test compares them).
#pragma once

#include <array>
#include <string>
#include <vector>

#include "command/command_types.h"

namespace stride::app {

struct StandConfig {
  std::string nominal_keyframe = "stand";   // keyframe of the robot model to stand in
  double duration_s = 2.5;                  // s, time to move from the start pose to it, (0, 60]
  std::array<double, 3> kp{150, 150, 150};  // N m/rad for HAA, HFE, KFE, each >= 0
  std::array<double, 3> kd{3, 3, 3};        // N m s/rad, each >= 0
  bool gravity_compensation = true;         // feed-forward holding torques, all feet in contact

  bool operator==(const StandConfig&) const = default;
};

struct SafetyConfig {
  double max_tilt_rad = 0.8;   // rad, roll or pitch beyond this latches damping, (0, pi/2]
  double torque_limit = 80.0;  // N m, feed-forward torque clamp, (0, the drives' limit]
  double kd_damping = 2.0;     // N m s/rad in the latched safe state, > 0
  // rad, soft limits for q* (and q +- margin): [lower, upper] within [-pi, pi], lower < upper
  std::array<double, 2> haa_limits{-0.72, 0.72};
  std::array<double, 2> hfe_limits{-2.6, 2.6};  // rad
  std::array<double, 2> kfe_limits{-2.9, 2.9};  // rad
  double joint_limit_margin = 0.15;             // rad, measured q beyond limit + margin latches damping, [0, 1]
  // rad/s for HAA, HFE, KFE, each in (0, 50]: |qd*| is clamped to it (counted), and a
  // measured |qd| beyond limit + joint_velocity_margin latches damping
  std::array<double, 3> joint_velocity_limits{15.0, 15.0, 15.0};
  double joint_velocity_margin = 0.0;  // rad/s, [0, 50]
  // drive gains: kp in [0, max_kp] N m/rad, kd in [0, max_kd] N m s/rad; beyond is clamped
  // (counted); every configured gain (stand, swing, stance) must lie within them
  double max_kp = 400.0;  // N m/rad, (0, 10000]
  double max_kd = 20.0;   // N m s/rad, (0, 1000]
  // IMU: | |quat_world_imu| - 1 | beyond the tolerance, or a gyro axis beyond the rate,
  // latches damping
  double imu_quat_norm_tolerance = 0.01;  // [1e-6, 0.5]
  double max_gyro_rate = 6.0;             // rad/s, (0, 100]
  // base collapse: base height above the mean stance foot centre below this fraction of
  // the nominal stand's, for longer than base_collapse_time_s, latches damping
  double base_collapse_fraction = 0.6;  // (0, 1)
  double base_collapse_time_s = 0.2;    // s, [0, 10]

  bool operator==(const SafetyConfig&) const = default;
};

// Timing rules of the safety layer: what a stall, a lost link or a slow controller
// looks like, and when it latches the safe state. After any period in which the drives
// damped, the controller never resumes standing or walking gains at once: it latches.
struct TimingConfig {
  double max_state_gap_s = 0.1;       // s in (0, 1], robot time between two states read; more: the
                                      // controller stalled or the link dropped -> latch
  double max_drive_damping_s = 0.05;  // s in (0, 1] a drive may report watchdog damping after the start
                                      // grace (a lost command stream); longer -> latch
  int start_grace_ticks = 10;         // [0, 10000] ticks at the start in which watchdog damping is expected
                                      // (the drives damp until the first command arrives)
  double tick_overrun_s = 0.0025;     // s wall in (0, 1], a tick (state read to command written) longer
                                      // than this is a deadline overrun (counted)
  int max_consecutive_overruns = 10;  // [1, 10000]: this many overruns in a row -> latch
  double max_tick_s = 0.25;           // s wall in (0, 10], one tick longer than this -> latch
  double max_plan_age_s = 0.5;        // s in (0, 10]: while walking, no new motion plan for longer -> latch

  bool operator==(const TimingConfig&) const = default;
};

// The operator's `recover` after a latch (README "The safety layer"): accepted only for a
// recoverable reason and a sane state; the stand-up behaviour then stands the robot up
// from where it lies, its holding torques ramped in from zero.
struct RecoveryConfig {
  double max_tilt_rad = 0.35;       // rad, roll and pitch must be within, (0, pi/2]
  double max_joint_velocity = 0.5;  // rad/s, every |qd| must be within (the robot at rest), (0, 50]
  double feedforward_ramp_s = 0.5;  // s, holding torques ramp from 0 to full over this, [0, 60]

  bool operator==(const RecoveryConfig&) const = default;
};

struct HalConfig {
  double connect_timeout_s = 30.0;  // s wall, waiting for the robot / simulator, (0, 3600]
  double state_timeout_s = 1.0;     // s wall, no new state for this long = stale: latch and exit, (0, 60]

  bool operator==(const HalConfig&) const = default;
};

struct PerceptionSettings {
  std::string config = "config/perception/perception.yaml";  // relative to the root
  int process_every_n_frames = 3;                            // map processing after every n-th fused frame, [1, 1000]
  double map_forward_offset_m = 0.7;                         // m, map window centre ahead of the base, [-5, 5]
  bool write_outputs = true;                                 // layer PNGs and map.csv into --out at the end
  // the walking controller plans on the perceived terrain (false: blind, the map is
  // still built and written; stride-controller --blind sets it false)
  bool use_map = true;

  bool operator==(const PerceptionSettings&) const = default;
};

// The locomotion pipeline (walking; used when the operator sends commands, e.g. from a
// scenario timeline). Paths relative to the root.
struct LocomotionSettings {
  std::string gait_dir = "config/gaits";
  std::vector<std::string> gaits{"trot", "flying_trot", "static_walk",
                                 "pace", "flying_pace", "dynamic_lateral_walk"};  // files <gait_dir>/<name>.yaml
  std::string motion_config = "config/motion/motion_optimizer.yaml";
  std::string torso_config = "config/motion/torso_control.yaml";
  std::string foothold_config = "config/foothold/foothold.yaml";
  std::string swing_config = "config/swing/swing.yaml";
  std::string wbc_config = "config/wbc/wbc.yaml";
  std::string contact_config = "config/estimation/contact.yaml";  // contact estimator
  int replan_every_n_ticks = 20;                                  // planner cycle period in control ticks, [1, 10000]
  double stand_hold_s = 0.5;        // s after the stand-up before walking takes over, [0, 60]
  double height_offset_m = -0.03;   // m, walking CoM height relative to the stand pose's, [-0.15, 0.15]
  double max_swing_reach_m = 0.58;  // m, swing-foot references are kept this close to the HFE, (0.3, 0.7)
                                    // joint (stretched knee: 0.62 m)
  // force ramps of the WBC (cap on n'f of a foot, from min_normal_force to the robot's
  // weight) while at least three feet stand: down over the last unload_time_s before
  // lift-off, up over the first load_time_s after touch-down [s], each [0, 1]
  double unload_time_s = 0.04;
  double load_time_s = 0.04;
  double max_acceleration = 0.5;      // m/s^2, ramp of the commanded velocity, > 0
  double max_yaw_acceleration = 1.0;  // rad/s^2, > 0
  // operator commands (timeline and command socket) beyond these are rejected:
  // |vx| [m/s], |vy| [m/s], |yaw rate| [rad/s] in the heading frame, each in (0, 5]
  std::array<double, 3> command_velocity_limits{0.6, 0.3, 0.6};
  // joint PD gains, each >= 0
  std::array<double, 3> swing_kp{60, 60, 60};  // N m/rad, swing legs (HAA, HFE, KFE)
  std::array<double, 3> swing_kd{2, 2, 2};     // N m s/rad
  std::array<double, 3> stance_kp{0, 0, 0};    // N m/rad, stance legs
  std::array<double, 3> stance_kd{0.5, 0.5, 0.5};

  bool operator==(const LocomotionSettings&) const = default;
};

// Which base state estimator runs (estimation/state_estimator.h). Paths relative to the root.
struct EstimationSettings {
  // "ekf" (the default: the proprioceptive filter with the contact estimator of
  // locomotion.contact_config) or "ground_truth" (the simulator's truth, standing in for
  // an external localisation; reports no estimate on the robot)
  std::string estimator = "ekf";
  std::string ekf_config = "config/estimation/ekf.yaml";  // the EKF's noise and gates

  bool operator==(const EstimationSettings&) const = default;
};

struct ControllerConfig {
  std::string model = "models/anymal/anymal.xml";  // relative to the install/source root
  double control_rate_hz = 400.0;                  // Hz, (0, 10000]
  HalConfig hal;
  EstimationSettings estimation;
  StandConfig stand;
  SafetyConfig safety;
  TimingConfig timing;
  RecoveryConfig recovery;
  PerceptionSettings perception;
  LocomotionSettings locomotion;
  command::ServerConfig command_socket;  // the operator's command socket (--command-socket)

  bool operator==(const ControllerConfig&) const = default;
};

// Throws config::ConfigError naming file, line, key and the allowed range.
ControllerConfig LoadControllerConfig(const std::string& path);

// The checks that need the robot model: safety.torque_limit within the drives' limit,
// stand.nominal_keyframe a keyframe of the model. Throws config::ConfigError located in
// the file at `path` (the file `config` was loaded from).
void CheckAgainstModel(const std::string& path, const ControllerConfig& config, double drive_torque_limit,
                       const std::vector<std::string>& keyframes);

// What the operator's commands may ask for under these settings.
command::CommandLimits CommandLimitsOf(const LocomotionSettings& settings);

}  // namespace stride::app
