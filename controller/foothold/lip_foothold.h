// Linear-inverted-pendulum footholds on the virtual plane (thesis Sec 3.2, eq 3.1-3.3).
// All vectors are plane-frame xy [m] or [m/s]; the plane's z components are dropped as
// in the thesis (footholds live in the plane). Real-time safe, header-only arithmetic.
#pragma once

#include <Eigen/Core>
#include <cmath>

namespace stride::foothold {

// eq 3.1: P_r_DesFF = P_r_Def + w_FF ( [v*_x, v*_y] + (omega*_z e_z) x P_r_BEE ).
//   p_plane_default         default foothold P_r_Def [m]
//   feedforward_gain_s      w_FF [s]
//   v_plane_base_desired    desired torso velocity in the plane, x and y [m/s]
//   omega_plane_base_desired_z  desired yaw rate about the plane normal [rad/s]
//   r_plane_base_foot       lever P_r_BEE from the base to the foot in the plane [m]
inline Eigen::Vector2d FeedforwardFoothold(const Eigen::Vector2d& p_plane_default, double feedforward_gain_s,
                                           const Eigen::Vector2d& v_plane_base_desired,
                                           double omega_plane_base_desired_z,
                                           const Eigen::Vector2d& r_plane_base_foot) {
  const Eigen::Vector2d turning(-omega_plane_base_desired_z * r_plane_base_foot.y(),
                                omega_plane_base_desired_z * r_plane_base_foot.x());
  return p_plane_default + feedforward_gain_s * (v_plane_base_desired + turning);
}

// eq 3.2: P_r_DesFB = w_FB sqrt(h / g) ([v_x, v_y] - [v*_x, v*_y]).
//   hip_height_m  h_i, hip to terrain along gravity [m] (negative values count as 0)
//   gravity_mps2  |g| [m/s^2] > 0
// Positive when the torso is faster than desired: the foot lands further ahead (capture
// point direction), which decelerates the torso.
inline Eigen::Vector2d FeedbackShift(double feedback_gain, double hip_height_m, double gravity_mps2,
                                     const Eigen::Vector2d& v_plane_base, const Eigen::Vector2d& v_plane_base_desired) {
  const double time_constant_s = std::sqrt(std::max(hip_height_m, 0.0) / gravity_mps2);
  return feedback_gain * time_constant_s * (v_plane_base - v_plane_base_desired);
}

// eq 3.3: P_r_Des = P_r_DesFF + P_r_DesFB.
inline Eigen::Vector2d DesiredFoothold(const Eigen::Vector2d& p_plane_desired_feedforward,
                                       const Eigen::Vector2d& feedback_shift) {
  return p_plane_desired_feedforward + feedback_shift;
}

}  // namespace stride::foothold
