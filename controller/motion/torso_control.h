// Torso orientation control (thesis Sec 4.1): a pitch-only torso orientation that follows a
// low-pass filtered terrain plane, looking ahead to the target footholds, and the path
// regularizer of the motion optimizer (eq 4.14) built from it.
//
// Plane (eq 4.1-4.2, c = 1): z = a x + b y + d with parameters pi = [a, b, d]; through the
// latest stance positions f_st,i (i = LF, RF, LH, RH) by least squares,
//   psi = F pi,  F = [x_i y_i 1] (4 x 3),  pi_hat = F^+ psi,  psi_i = z_st,i.
// Adapted plane pi*: same F, heights blended towards the target footholds with the swing
// phase alpha_i in [0, 1] of each leg (0: lift-off / stance, 1: touch-down):
//   psi*_i = (1 - alpha_i) z_st,i + alpha_i z_fh,i.
// Filter (Sec 4.1.2): first-order low-pass on pi*, exact discretisation of
//   T dpi/dt = pi* - pi   ->   pi <- pi + (1 - exp(-dt / T)) (pi* - pi).
// Orientation Pi_torso(yaw, pitch, 0): roll discarded, yaw = the heading psi_h, and the
// pitch of the filtered plane along the heading scaled by lambda in [0, 1/2] (psi' =
// lambda psi scales the slope):
//   s = a cos(psi_h) + b sin(psi_h),  pitch = -atan(lambda s)
// (R = Rz(yaw) Ry(pitch) Rx(roll), so a positive pitch lowers the nose: a step up ahead,
// s > 0, gives a negative pitch).
//
// Frames: every input and output in one horizontal frame (the plane frame P of the
// motion optimizer, or the world frame I): positions [m], angles [rad].
// Lifecycle: Configure (may throw) -> Reset -> Update per control / planner tick (no
// allocation, no throw). MakePathRegularizer allocates the knots (planner thread).
#pragma once

#include <Eigen/Core>
#include <array>
#include <string>

#include "gait/gait_pattern.h"
#include "motion/motion_problem.h"

namespace stride::motion {

struct TorsoControlConfig {
  double time_constant = 0.25;   // [s] T of the first-order low-pass filter (> 0)
  double pitch_scale = 0.5;      // [-] lambda in [0, 0.5]
  double nominal_height = 0.50;  // [m] CoM height above the filtered plane (regularizer), (0, 2]
  double knot_spacing = 0.1;     // [s] time between regularizer knots (> 0)

  bool operator==(const TorsoControlConfig&) const = default;
};

// Throws std::invalid_argument naming the first invalid field.
void Validate(const TorsoControlConfig& config);
// Strict YAML (config/motion/torso_control.yaml); throws config::ConfigError.
TorsoControlConfig LoadTorsoControlConfig(const std::string& path);

// z = a x + b y + d (eq 4.2)
struct PlaneParameters {
  double a = 0.0, b = 0.0, d = 0.0;
  double Height(double x, double y) const { return a * x + b * y + d; }
};

// Least-squares plane through four points (F^+ psi, eq 4.2), with the heights psi given
// separately from the points' xy (psi_i replaces p[i].z()). Degenerate xy layouts
// (collinear feet) give the minimum-norm solution of the pseudo-inverse.
PlaneParameters FitPlane(const std::array<Eigen::Vector3d, gait::kNumLegs>& points,
                         const std::array<double, gait::kNumLegs>& heights);
PlaneParameters FitPlane(const std::array<Eigen::Vector3d, gait::kNumLegs>& points);

struct TorsoInputs {
  std::array<Eigen::Vector3d, gait::kNumLegs> p_stance;  // latest stance position per leg [m]
  std::array<Eigen::Vector3d, gait::kNumLegs> p_target;  // target foothold per leg [m]
  std::array<double, gait::kNumLegs> swing_phase{};      // alpha, 0 for stance legs [-]
  double heading = 0.0;                                  // psi_h [rad]
};

class TorsoController {
 public:
  void Configure(const TorsoControlConfig& config);  // Validate; keeps the filter state
  // Filter state set to `plane` (e.g. the first stance plane): no transient at start.
  void Reset(const PlaneParameters& plane);
  // One filter step of dt [s] (>= 0) towards the adapted plane of `in`.
  void Update(const TorsoInputs& in, double dt);

  const PlaneParameters& stance_plane() const { return stance_; }      // pi_hat
  const PlaneParameters& adapted_plane() const { return adapted_; }    // pi*
  const PlaneParameters& filtered_plane() const { return filtered_; }  // low-passed pi*
  double yaw() const { return yaw_; }
  double pitch() const;  // of the filtered plane along the heading, scaled by lambda
  double roll() const { return 0.0; }

  // Path regularizer pi (eq 4.14) over [0, horizon]: the CoM starts at xy_init, moves
  // with the plane-frame velocity v_ref turning at yaw_rate (as in the final state of
  // eq 4.12), at nominal_height above the filtered plane; yaw from the heading plus
  // yaw_rate t, pitch = pitch() (constant over the horizon), roll 0. Velocities are the
  // time derivatives of these poses.
  void MakePathRegularizer(const Eigen::Vector2d& xy_init, const Eigen::Vector2d& v_ref, double yaw_rate,
                           double horizon, PathRegularizer* path) const;

 private:
  TorsoControlConfig config_;
  PlaneParameters stance_, adapted_, filtered_;
  double yaw_ = 0.0;
  bool initialised_ = false;
};

}  // namespace stride::motion
