// Virtual plane frame Pi(P_O, P_n) of thesis Sec 3.1.
//
// A least-squares plane z = a x + b y + d (world frame, the c = 1 form of eq 4.1) is
// fitted through the previous footholds of the legs (the current stance positions and,
// for legs in swing, their lift-off positions). The frame's
//   origin  P_O = footprint centre (mean of the points) moved along gravity onto the
//                 plane (a least-squares plane with intercept passes through the mean,
//                 so this equals the mean unless the fit fell back, see below),
//   z-axis  P_n = unit plane normal (a, b, -1) flipped to point up,
//   x-axis  the plane tangent whose top view is the heading direction,
//   y-axis  P_n x x-axis.
// All quantities SI, world frame unless the name says otherwise. Real-time safe: fixed
// size, no allocation, no throw.
#pragma once

#include <Eigen/Core>
#include <span>

namespace stride::foothold {

struct VirtualPlane {
  Eigen::Vector3d p_world_origin = Eigen::Vector3d::Zero();     // P_O [m]
  Eigen::Matrix3d R_world_plane = Eigen::Matrix3d::Identity();  // columns: plane x, y, n
  // plane z = slope_x * x + slope_y * y + offset in world coordinates
  double slope_x = 0.0;  // a [-]
  double slope_y = 0.0;  // b [-]
  double offset = 0.0;   // d [m]
  // false when the points did not determine a plane (fewer than 3, or collinear within
  // the tolerance): the plane is then horizontal through the mean height.
  bool fitted = false;

  Eigen::Vector3d normal_world() const { return R_world_plane.col(2); }
  // Plane height below/above a world xy position [m].
  double HeightAt(double x_world, double y_world) const { return slope_x * x_world + slope_y * y_world + offset; }
  // World point -> plane coordinates (z is the signed distance along P_n) [m].
  Eigen::Vector3d ToPlane(const Eigen::Vector3d& p_world) const {
    return R_world_plane.transpose() * (p_world - p_world_origin);
  }
  // Plane xy -> world point on the plane [m].
  Eigen::Vector3d PlanePointToWorld(const Eigen::Vector2d& p_plane) const {
    return p_world_origin + R_world_plane.leftCols<2>() * p_plane;
  }
  // World vector -> plane coordinates (rotation only).
  Eigen::Vector3d VectorToPlane(const Eigen::Vector3d& v_world) const { return R_world_plane.transpose() * v_world; }
  // The world point on the plane straight below/above p_world (along gravity, world -z),
  // in plane coordinates (z = 0) [m]. Telescopic-strut projection of thesis Sec 3.2.1.
  Eigen::Vector2d ProjectAlongGravity(const Eigen::Vector3d& p_world) const;
  // World xy -> plane xy of the plane point at that world xy [m].
  Eigen::Vector2d WorldXyToPlane(const Eigen::Vector2d& p_world_xy) const;
};

// Least-squares plane through `p_world_points` (any count; >= 3 non-collinear for a
// real fit) with its x-axis along the horizontal part of `heading_world` lifted onto the
// plane. A vertical or zero heading falls back to the world x-axis.
// `collinear_tolerance_m2`: the fit falls back to a horizontal plane when the smallest
// eigenvalue-like determinant of the xy scatter (per point, [m^2]) is below it.
VirtualPlane FitVirtualPlane(std::span<const Eigen::Vector3d> p_world_points, const Eigen::Vector3d& heading_world,
                             double collinear_tolerance_m2 = 1e-6);

// Heading of a four-leg footprint (LF, RF, LH, RH order): mid-front minus mid-hind,
// horizontal, unit. Returns world x when the footprint is degenerate.
Eigen::Vector3d FootprintHeading(std::span<const Eigen::Vector3d, 4> p_world_feet);

}  // namespace stride::foothold
