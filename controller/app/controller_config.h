// stride-controller's configuration (config/controller/*.yaml), read strictly:
// every key below is required, unknown keys are errors (file:line and key).
#pragma once

#include <array>
#include <string>
#include <vector>

#include "command/command_types.h"

namespace stride::app {

struct StandConfig {
  std::string nominal_keyframe = "stand";  // keyframe of the robot model to stand in
  double duration_s = 2.5;                 // s, time to move from the start pose to it
  std::array<double, 3> kp{150, 150, 150};  // N m/rad for HAA, HFE, KFE
  std::array<double, 3> kd{3, 3, 3};        // N m s/rad
  bool gravity_compensation = true;         // feed-forward holding torques, all feet in contact
};

struct SafetyConfig {
  double max_tilt_rad = 0.8;        // rad, roll or pitch beyond this latches damping
  double torque_limit = 80.0;       // N m, feed-forward torque clamp
  double kd_damping = 2.0;          // N m s/rad in the latched safe state
  std::array<double, 2> haa_limits{-0.72, 0.72};   // rad, soft limits for q* (and q +- margin)
  std::array<double, 2> hfe_limits{-2.6, 2.6};     // rad
  std::array<double, 2> kfe_limits{-2.9, 2.9};     // rad
  double joint_limit_margin = 0.15;  // rad, measured q beyond limit + margin latches damping
};

// Timing rules of the safety layer: what a stall, a lost link or a slow controller
// looks like, and when it latches the safe state. After any period in which the drives
// damped, the controller never resumes standing or walking gains at once: it latches.
struct TimingConfig {
  double max_state_gap_s = 0.05;       // s of robot time between two states read; more: the
                                       // controller stalled or the link dropped -> latch
  double max_drive_damping_s = 0.02;   // s a drive may report watchdog damping after the start
                                       // grace (a lost command stream); longer -> latch
  int start_grace_ticks = 10;          // ticks at the start in which watchdog damping is expected
                                       // (the drives damp until the first command arrives)
  double tick_overrun_s = 0.0025;      // s wall, a tick (state read to command written) longer
                                       // than this is a deadline overrun (counted)
  int max_consecutive_overruns = 10;   // this many overruns in a row -> latch
  double max_tick_s = 0.25;            // s wall, one tick longer than this -> latch
};

struct HalConfig {
  double connect_timeout_s = 20.0;  // s wall, waiting for the robot / simulator
  double state_timeout_s = 1.0;     // s wall, no new state for this long = stale: latch and exit
};

struct PerceptionSettings {
  std::string config = "config/perception/perception.yaml";  // relative to the root
  int process_every_n_frames = 3;  // map processing after every n-th fused frame
  double map_forward_offset_m = 0.7;  // m, map window centre ahead of the base
  bool write_outputs = true;       // layer PNGs and map.csv into --out at the end
};

// The locomotion pipeline (walking; used when the operator sends commands, e.g. from a
// scenario timeline). Paths relative to the root.
struct LocomotionSettings {
  std::string gait_dir = "config/gaits";
  std::vector<std::string> gaits{"trot"};            // files <gait_dir>/<name>.yaml
  std::string motion_config = "config/motion/motion_optimizer.yaml";
  std::string torso_config = "config/motion/torso_control.yaml";
  std::string foothold_config = "config/foothold/foothold.yaml";
  std::string swing_config = "config/swing/swing.yaml";
  std::string wbc_config = "config/wbc/wbc.yaml";
  int replan_every_n_ticks = 20;      // planner cycle period in control ticks
  double stand_hold_s = 0.5;          // s after the stand-up before walking takes over
  double height_offset_m = -0.03;     // m, walking CoM height relative to the stand pose's
  double max_swing_reach_m = 0.58;    // m, swing-foot references are kept this close to the HFE
                                      // joint (stretched knee: 0.62 m)
  double max_acceleration = 0.5;      // m/s^2, ramp of the commanded velocity
  double max_yaw_acceleration = 1.0;  // rad/s^2
  // operator commands (timeline and command socket) beyond these are rejected:
  // |vx| [m/s], |vy| [m/s], |yaw rate| [rad/s] in the heading frame
  std::array<double, 3> command_velocity_limits{0.6, 0.3, 0.6};
  std::array<double, 3> swing_kp{60, 60, 60};   // N m/rad, swing legs (HAA, HFE, KFE)
  std::array<double, 3> swing_kd{2, 2, 2};      // N m s/rad
  std::array<double, 3> stance_kp{0, 0, 0};     // N m/rad, stance legs
  std::array<double, 3> stance_kd{0.5, 0.5, 0.5};
};

struct ControllerConfig {
  std::string model = "models/anymal/anymal.xml";  // relative to the install/source root
  double control_rate_hz = 400.0;
  HalConfig hal;
  StandConfig stand;
  SafetyConfig safety;
  TimingConfig timing;
  PerceptionSettings perception;
  LocomotionSettings locomotion;
};

// Throws config::ConfigError naming file, line and key.
ControllerConfig LoadControllerConfig(const std::string& path);

// What the operator's commands may ask for under these settings.
command::CommandLimits CommandLimitsOf(const LocomotionSettings& settings);

}  // namespace stride::app
