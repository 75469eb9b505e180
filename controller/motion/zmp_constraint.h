// ZMP stability constraint (thesis eq 4.19-4.21) for a horizontal plane frame P
// (normal n = e_z; all inputs are expressed in P).
//
// Gravito-inertial wrench about the origin of P (eq 4.20), g = (0, 0, -gravity):
//   F = m (g - p_ddot),  M = m p x (g - p_ddot) - L_dot,
// with L_dot ~= diag(inertia) (roll_ddot, pitch_ddot, yaw_ddot) (small angles, base
// inertia taken about axes aligned with P). The ZMP is p_zmp = n x M / (n' F) (eq 4.19) and
// an edge (d, r) of the support polygon requires d' p_zmp + r >= 0 (eq 4.21). Multiplying
// by -n'F / (m gravity) > 0 (F_z < 0 while not in free fall) gives the smooth row
//   h_zmp = (d_x M_y - d_y M_x - r m (g - p_ddot)_z) / (m gravity) >= 0   [m]
// which equals the signed distance d' p_zmp + r when the CoM is static.
// Real-time safe except SupportPolygon (allocation-free too: fixed-size arrays).
#pragma once

#include <Eigen/Core>
#include <array>

#include "motion/quintic_spline.h"

namespace stride::motion {

// Half-plane d' p + r >= 0 in the xy plane of P, |d| = 1.
struct Edge {
  Eigen::Vector2d d = Eigen::Vector2d::Zero();
  double r = 0.0;
};

// Up to 4 edges: >= 3 feet: convex hull shrunk by `margin`; 2 feet: strip of half width
// `line_half_width` around the segment between them (4 rows: 2 sides, 2 end caps);
// 1 foot: square of half width `point_half_width`; 0 feet: no edges.
struct SupportPolygon {
  std::array<Edge, 4> edges{};
  int num_edges = 0;
};
SupportPolygon MakeSupportPolygon(const Eigen::Vector2d* feet, int num_feet, double margin, double line_half_width,
                                  double point_half_width);

struct ZmpModel {
  double mass = 52.13;
  double gravity = 9.81;
  Eigen::Vector3d inertia{1.2, 3.0, 3.0};
};

// h_zmp for pose zeta and acceleration zeta_ddot (6-vectors), and its gradients with
// respect to zeta and zeta_ddot (if non-null). h_zmp is bilinear in (zeta, zeta_ddot);
// the only nonzero second derivatives are returned by ZmpCrossHessian.
double ZmpRow(const ZmpModel& model, const Edge& edge, const Vector6d& zeta, const Vector6d& zeta_ddot,
              Vector6d* d_zeta, Vector6d* d_zeta_ddot);

// d2 h_zmp / (d zeta d zeta_ddot) (6 x 6, constant); d2h/dzeta2 = d2h/dzeta_ddot2 = 0.
Matrix6d ZmpCrossHessian(const ZmpModel& model, const Edge& edge);

}  // namespace stride::motion
