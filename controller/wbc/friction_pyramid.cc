#include "wbc/friction_pyramid.h"

#include <Eigen/Geometry>
#include <algorithm>

namespace stride::wbc {

ContactFrame MakeContactFrame(const Eigen::Vector3d& n_world, const Eigen::Vector3d& heading_world) {
  ContactFrame frame;
  const double norm = n_world.norm();
  frame.n_world = (norm > 1e-9 && n_world.allFinite()) ? Eigen::Vector3d(n_world / norm) : Eigen::Vector3d::UnitZ();
  const Eigen::Vector3d& n = frame.n_world;
  for (const Eigen::Vector3d& candidate :
       {heading_world, Eigen::Vector3d(Eigen::Vector3d::UnitX()), Eigen::Vector3d(Eigen::Vector3d::UnitY())}) {
    if (!candidate.allFinite()) continue;
    const Eigen::Vector3d tangent = candidate - candidate.dot(n) * n;
    if (tangent.norm() > 1e-6 * std::max(1.0, candidate.norm())) {
      frame.h_world = tangent.normalized();
      break;
    }
  }
  frame.l_world = n.cross(frame.h_world);
  return frame;
}

Eigen::Matrix<double, 4, 3> FrictionPyramidRows(const ContactFrame& frame, double mu) {
  Eigen::Matrix<double, 4, 3> rows;
  rows.row(0) = (frame.h_world - mu * frame.n_world).transpose();
  rows.row(1) = (-frame.h_world - mu * frame.n_world).transpose();
  rows.row(2) = (frame.l_world - mu * frame.n_world).transpose();
  rows.row(3) = (-frame.l_world - mu * frame.n_world).transpose();
  return rows;
}

}  // namespace stride::wbc
