// Linearised friction cone at one foot in that foot's own terrain frame (thesis eq 5.3).
//
// Frame: n = unit terrain normal at the contact (world), h = torso heading projected
// onto the tangent plane, l = n x h (lateral). The Coulomb cone |f_t| <= mu n'f (eq 5.2)
// is replaced by the four rows
//
//   (h - mu n)' f <= 0,  -(h + mu n)' f <= 0,  (l - mu n)' f <= 0,  -(l + mu n)' f <= 0,
//
// i.e. |h'f| <= mu n'f and |l'f| <= mu n'f. This pyramid circumscribes the cone at its
// corners (|f_t| up to sqrt(2) mu n'f); pass mu / sqrt(2) for an inscribed pyramid.
#pragma once

#include <Eigen/Core>

namespace stride::wbc {

struct ContactFrame {
  Eigen::Vector3d h_world = Eigen::Vector3d::UnitX();  // tangent, heading direction
  Eigen::Vector3d l_world = Eigen::Vector3d::UnitY();  // tangent, lateral
  Eigen::Vector3d n_world = Eigen::Vector3d::UnitZ();  // unit normal
};

// Builds the frame from a (not necessarily unit) normal and the torso heading (world).
// A zero / non-finite normal falls back to world z; a heading parallel to the normal
// falls back to world x, then world y. Does not allocate.
ContactFrame MakeContactFrame(const Eigen::Vector3d& n_world, const Eigen::Vector3d& heading_world);

// Rows P (4 x 3) of eq 5.3, P f_world <= 0.
Eigen::Matrix<double, 4, 3> FrictionPyramidRows(const ContactFrame& frame, double mu);

}  // namespace stride::wbc
