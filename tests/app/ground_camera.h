// ANYmal's front depth camera looking at flat ground z = 0, from any base pose: the
// header of its frames and the planar depth it sees (ray-plane intersection, the scene's
// geometry as the oracle). For the perception pipeline and runtime tests.
#pragma once

#include <Eigen/Geometry>
#include <cmath>
#include <cstddef>
#include <vector>

#include "hal/depth_image.h"
#include "hal/robot_types.h"

namespace stride::app::ground_camera {

// 424 x 240, 58 deg vertical field of view, 60 deg down, at the front of the base.
inline hal::DepthFrameHeader FrontCameraHeader() {
  const hal::PinholeIntrinsics k = hal::PinholeIntrinsics::FromFovy(424, 240, 58.0);
  hal::DepthFrameHeader h;
  h.width = k.width;
  h.height = k.height;
  h.fx = k.fx;
  h.fy = k.fy;
  h.cx = k.cx;
  h.cy = k.cy;
  h.p_base_camera = {0.48373, 0.0175, -0.04195};
  Eigen::Matrix3d R_base_camera;  // optical frame: x right, y down, z forward
  R_base_camera.col(0) << 0.0, -1.0, 0.0;
  R_base_camera.col(1) << -0.5, 0.0, -std::sqrt(3.0) / 2.0;
  R_base_camera.col(2) << std::sqrt(3.0) / 2.0, 0.0, -0.5;
  const Eigen::Quaterniond q(R_base_camera);
  h.quat_base_camera = {q.w(), q.x(), q.y(), q.z()};
  return h;
}

// The planar depth of the ground z = `ground_z` seen by the camera of `h` on a base at
// p_world_base with orientation q_world_base, into `depth` (h.width x h.height, 0 where
// a ray misses the ground). Allocates nothing.
inline void RenderGroundDepth(const hal::DepthFrameHeader& h, const Eigen::Vector3d& p_world_base,
                              const Eigen::Quaterniond& q_world_base, double ground_z, float* depth) {
  const Eigen::Quaterniond q_base_camera(h.quat_base_camera[0], h.quat_base_camera[1], h.quat_base_camera[2],
                                         h.quat_base_camera[3]);
  const Eigen::Matrix3d R = (q_world_base * q_base_camera).toRotationMatrix();
  const Eigen::Vector3d c =
      p_world_base + q_world_base * Eigen::Vector3d(h.p_base_camera[0], h.p_base_camera[1], h.p_base_camera[2]);
  for (int v = 0; v < h.height; ++v) {
    for (int u = 0; u < h.width; ++u) {
      // the ray with unit planar depth: the distance along it is the planar depth
      const Eigen::Vector3d ray = R * Eigen::Vector3d((u - h.cx) / h.fx, (v - h.cy) / h.fy, 1.0);
      const double t = ray.z() < -1e-3 ? (ground_z - c.z()) / ray.z() : 0.0;
      depth[static_cast<std::size_t>(v) * h.width + u] = static_cast<float>(t > 0.0 ? t : 0.0);
    }
  }
}

// The same for a level base at height `base_z` over the origin, as a new image.
inline std::vector<float> FlatGroundDepth(const hal::DepthFrameHeader& h, double base_z) {
  std::vector<float> depth(static_cast<std::size_t>(h.width) * h.height, 0.0f);
  RenderGroundDepth(h, Eigen::Vector3d(0, 0, base_z), Eigen::Quaterniond::Identity(), 0.0, depth.data());
  return depth;
}

}  // namespace stride::app::ground_camera
