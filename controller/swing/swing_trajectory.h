// Swing-foot trajectories (thesis Sec 1.1: from lift-off to the continuously updated target
// foothold) in the world frame, time t measured from lift-off [s].
//
// Horizontal (x, y): one quintic from the state at the last (re)target time to the
// target with zero velocity and acceleration at t_h1, over the window [t_h0, t_h1]:
// normally [0, T]; over terrain (the SwingClearance hook's height above the lift-off by
// more than terrain_step_m: a step up) the foot first lifts, t_h0 = lift_phase * T, and
// when the terrain is that much above the target (a step down, or a foothold behind an
// edge) it moves over and then descends, t_h1 = (1 - descend_phase) * T. So neither the
// foot nor the shank behind it sweeps into a riser. The window is chosen at Start and
// again at each re-target before t_h0; once the foot moves it stays.
// Vertical (z): an ascent quintic to the apex at t_apex = apex_phase * T with
//   z_apex = max(z_liftoff + apex_height_m, h_terrain + clearance_margin_m)
//   (h_terrain: highest terrain from the current foot xy to the target xy, from the
//   optional SwingClearance hook, which covers the target too), or without it (or when
//   it returns NaN: blind) z_apex = max(z_liftoff, z_target) + apex_height_m,
//   vertical velocity 0 and acceleration -24 (z_apex - max(z_liftoff, z_target)) / T^2
//   there (the curvature of the sextic bump 64 h s^3 (1-s)^3, which keeps both segments
//   monotone), then a descent quintic to the target with zero velocity and acceleration.
// Lift-off starts from rest (zero velocity and acceleration).
// Extension (a late touch-down: the planned touch-down came without contact, e.g. the
// step down was deeper than the map said): EvaluateExtension(t_e) moves the foot on
// straight down from the target at extension_speed_mps, at most max_extension_m deep.
//
// Re-targeting at time t re-plans every segment that has not finished from the current
// (position, velocity, acceleration), so position, velocity and acceleration stay
// continuous. Exceptions that keep the curve well conditioned:
//   - within retarget_freeze_time_s of touch-down the new target is ignored (kFrozen);
//   - within min_ascent_replan_time_s before the apex the ascent (and so the apex
//     height) is kept and only the descent moves.
//
// Lifecycle: Configure (validates, throws std::invalid_argument) -> Start -> Retarget* ->
// Evaluate. Start, Retarget and Evaluate are real-time safe: no allocation, no throw.
#pragma once

#include <Eigen/Core>
#include <string>

#include "config/strict_yaml.h"
#include "swing/quintic.h"

namespace stride::swing {

struct SwingConfig {
  double apex_height_m = 0.08;             // above the higher of lift-off and target [m], [0, 1]
  double apex_phase = 0.5;                 // t_apex / T [-], in [0.2, 0.8]
  double clearance_margin_m = 0.06;        // apex above the hook's terrain height [m], [0, 1]
  double retarget_freeze_time_s = 0.03;    // no re-targeting this close to touch-down [s], [0, 1]
  double min_ascent_replan_time_s = 0.02;  // no apex change this close to the apex [s], [0, 1]
  double lift_phase = 0.25;                // step up: horizontal motion starts at this phase [-], [0, 0.45]
  double descend_phase = 0.25;             // step down: horizontal motion ends this early [-], [0, 0.45]
  double terrain_step_m = 0.05;            // terrain this far above lift-off / target is a step [m], [0, 1]
  double extension_speed_mps = 0.4;        // downwards speed of a late touch-down [m/s], [0, 2]
  double max_extension_m = 0.10;           // deepest extension below the target [m], [0, 0.3]

  bool operator==(const SwingConfig&) const = default;
};
void Validate(const SwingConfig& config);  // throws std::invalid_argument
// Strict YAML: a mapping with exactly the fields above (calls Finish()).
SwingConfig ReadSwingConfig(const config::StrictMap& map);
// A file whose root has the single key `swing`.
SwingConfig LoadSwingConfigFile(const std::string& path);
SwingConfig LoadSwingConfigString(const std::string& yaml, const std::string& name);

// Terrain-clearance hook. Implementations used by the controller must be real-time safe.
class SwingClearance {
 public:
  virtual ~SwingClearance() = default;
  // Highest terrain height [m, world z] along the segment p_start -> p_end (world xy),
  // or NaN when unknown (then ignored).
  virtual double MaxTerrainHeight(const Eigen::Vector2d& p_world_start, const Eigen::Vector2d& p_world_end) const = 0;
};

enum class SwingStatus {
  kOk,
  kNotConfigured,
  kNotStarted,    // Retarget before Start
  kInvalidInput,  // non-finite input or duration <= 0: nothing changed
  kFrozen,        // re-target ignored (touch-down too close)
};
const char* ToString(SwingStatus status);

struct SwingState {
  Eigen::Vector3d p_world_foot = Eigen::Vector3d::Zero();  // [m]
  Eigen::Vector3d v_world_foot = Eigen::Vector3d::Zero();  // [m/s]
  Eigen::Vector3d a_world_foot = Eigen::Vector3d::Zero();  // [m/s^2]
};

class SwingTrajectory {
 public:
  void Configure(const SwingConfig& config);

  // New swing from rest at p_world_liftoff towards p_world_target, touch-down at
  // t = duration_s (> 0). `clearance` may be null.
  SwingStatus Start(const Eigen::Vector3d& p_world_liftoff, const Eigen::Vector3d& p_world_target, double duration_s,
                    const SwingClearance* clearance = nullptr);
  // Moves the target at time t_s (since lift-off); see the top for the rules.
  SwingStatus Retarget(double t_s, const Eigen::Vector3d& p_world_target, const SwingClearance* clearance = nullptr);

  // State at t_s, clamped to [0, duration] (after touch-down: the target at rest).
  SwingState Evaluate(double t_s) const;
  // State t_extension_s (>= 0) after the planned touch-down while the foot extends
  // downwards (see the top); t = 0 is the target.
  SwingState EvaluateExtension(double t_extension_s) const;

  double duration_s() const { return duration_s_; }
  double apex_time_s() const { return t_apex_s_; }
  double apex_height_world_m() const { return z_apex_m_; }  // planned z_apex [m]
  const Eigen::Vector3d& p_world_target() const { return p_world_target_; }
  bool started() const { return started_; }

 private:
  // the hook's highest terrain from p_world_from to the target (NaN: no hook or unknown)
  static double TerrainHeight(const Eigen::Vector2d& p_world_from, const Eigen::Vector3d& p_world_target,
                              const SwingClearance* clearance);
  double ApexHeight(const Eigen::Vector3d& p_world_target, double h_terrain) const;
  double ApexAcceleration(double z_apex, double z_target) const;
  // the horizontal window [t_h0_s_, t_h1_s_] for this target and terrain (see the top)
  void ChooseHorizontalWindow(const Eigen::Vector3d& p_world_target, double h_terrain);

  SwingConfig config_;
  bool configured_ = false;
  bool started_ = false;
  double duration_s_ = 0.0;
  double t_apex_s_ = 0.0;
  double z_apex_m_ = 0.0;
  double a_apex_ = 0.0;
  double t_h0_s_ = 0.0, t_h1_s_ = 0.0;
  Eigen::Vector3d p_world_liftoff_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d p_world_target_ = Eigen::Vector3d::Zero();
  Quintic x_, y_, ascent_, descent_;
};

}  // namespace stride::swing
