#include "foothold/virtual_plane.h"

#include <Eigen/Dense>
#include <cmath>

namespace stride::foothold {

Eigen::Vector2d VirtualPlane::ProjectAlongGravity(const Eigen::Vector3d& p_world) const {
  const Eigen::Vector3d on_plane(p_world.x(), p_world.y(), HeightAt(p_world.x(), p_world.y()));
  return ToPlane(on_plane).head<2>();
}

Eigen::Vector2d VirtualPlane::WorldXyToPlane(const Eigen::Vector2d& p_world_xy) const {
  return ProjectAlongGravity(Eigen::Vector3d(p_world_xy.x(), p_world_xy.y(), 0.0));
}

VirtualPlane FitVirtualPlane(std::span<const Eigen::Vector3d> p_world_points, const Eigen::Vector3d& heading_world,
                             double collinear_tolerance_m2) {
  VirtualPlane plane;
  const int n = static_cast<int>(p_world_points.size());
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const auto& p : p_world_points) mean += p;
  if (n > 0) mean /= n;

  // centred normal equations of z = a x + b y + d: [Sxx Sxy; Sxy Syy] [a; b] = [Sxz; Syz]
  double sxx = 0, sxy = 0, syy = 0, sxz = 0, syz = 0;
  for (const auto& p : p_world_points) {
    const Eigen::Vector3d q = p - mean;
    sxx += q.x() * q.x();
    sxy += q.x() * q.y();
    syy += q.y() * q.y();
    sxz += q.x() * q.z();
    syz += q.y() * q.z();
  }
  const double det = sxx * syy - sxy * sxy;
  // det / n^2 is the product of the scatter's principal variances [m^4]; compare its
  // square root (a geometric-mean variance [m^2]) with the tolerance
  const double scale = n > 0 ? std::sqrt(std::max(det, 0.0)) / n : 0.0;
  if (n >= 3 && scale > collinear_tolerance_m2) {
    plane.slope_x = (syy * sxz - sxy * syz) / det;
    plane.slope_y = (sxx * syz - sxy * sxz) / det;
    plane.fitted = true;
  }
  plane.offset = mean.z() - plane.slope_x * mean.x() - plane.slope_y * mean.y();
  plane.p_world_origin = mean;

  // normal of a x + b y - z + d = 0, pointing up
  const Eigen::Vector3d normal = Eigen::Vector3d(-plane.slope_x, -plane.slope_y, 1.0).normalized();
  // x-axis: the plane tangent straight above/below the horizontal heading, so the
  // heading seen from above is kept
  Eigen::Vector2d h(heading_world.x(), heading_world.y());
  if (h.norm() < 1e-9) h = Eigen::Vector2d::UnitX();
  Eigen::Vector3d x_axis(h.x(), h.y(), plane.slope_x * h.x() + plane.slope_y * h.y());
  x_axis.normalize();
  plane.R_world_plane.col(0) = x_axis;
  plane.R_world_plane.col(1) = normal.cross(x_axis);
  plane.R_world_plane.col(2) = normal;
  return plane;
}

Eigen::Vector3d FootprintHeading(std::span<const Eigen::Vector3d, 4> p_world_feet) {
  Eigen::Vector3d h = 0.5 * (p_world_feet[0] + p_world_feet[1]) - 0.5 * (p_world_feet[2] + p_world_feet[3]);
  h.z() = 0.0;
  const double norm = h.norm();
  if (norm < 1e-6) return Eigen::Vector3d::UnitX();
  return h / norm;
}

}  // namespace stride::foothold
