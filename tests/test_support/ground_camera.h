// ANYmal's front depth camera looking at analytic ground, the scene's geometry as the
// oracle (ray-plane intersection): the header of its frames, the planar depth of flat
// ground z = 0 from any base pose, and of a floor with a step. For the perception
// pipeline and runtime tests and the perception benchmarks.
#pragma once

#include <Eigen/Geometry>
#include <cmath>
#include <cstddef>
#include <vector>

#include "hal/depth_image.h"
#include "hal/robot_types.h"

namespace stride::testing::ground_camera {

// 424 x 240, 58 deg vertical field of view.
inline hal::PinholeIntrinsics FrontIntrinsics() { return hal::PinholeIntrinsics::FromFovy(424, 240, 58.0); }

// The optical frame (x right, y down, z forward) of the front camera in the base frame
// (models/anymal: depth_front), 60 deg down, at the front of the base.
inline Eigen::Isometry3d FrontCameraInBase() {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear().col(0) << 0.0, -1.0, 0.0;
  T.linear().col(1) << -0.5, 0.0, -std::sqrt(3.0) / 2.0;
  T.linear().col(2) << std::sqrt(3.0) / 2.0, 0.0, -0.5;
  T.translation() << 0.48373, 0.0175, -0.04195;
  return T;
}

// The header of the front camera's frames (stamp 0).
inline hal::DepthFrameHeader FrontCameraHeader() {
  const hal::PinholeIntrinsics k = FrontIntrinsics();
  hal::DepthFrameHeader h;
  h.width = k.width;
  h.height = k.height;
  h.fx = k.fx;
  h.fy = k.fy;
  h.cx = k.cx;
  h.cy = k.cy;
  const Eigen::Isometry3d T = FrontCameraInBase();
  h.p_base_camera = {T.translation().x(), T.translation().y(), T.translation().z()};
  const Eigen::Quaterniond q(T.linear());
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

// The planar depth of a floor z = 0 with a step up by `step_height_m` whose face is the
// plane x = `edge_x_m` (higher for x >= edge_x_m), seen by a camera with optical frame
// T_world_camera and intrinsics `k` (0 where a ray misses the floor).
inline std::vector<float> StepDepth(const Eigen::Isometry3d& T_world_camera, const hal::PinholeIntrinsics& k,
                                    double edge_x_m = 1.0, double step_height_m = 0.15) {
  std::vector<float> depth(static_cast<std::size_t>(k.width) * k.height, 0.0f);
  const Eigen::Vector3d c = T_world_camera.translation();
  for (int v = 0; v < k.height; ++v) {
    for (int u = 0; u < k.width; ++u) {
      const Eigen::Vector3d w = T_world_camera.linear() * Eigen::Vector3d((u - k.cx) / k.fx, (v - k.cy) / k.fy, 1);
      if (w.z() >= 0.0) continue;
      double t = -c.z() / w.z();
      if (c.x() + t * w.x() >= edge_x_m) {
        // past the edge: the top of the step, or its face where the ray hits that first
        const double t_top = (step_height_m - c.z()) / w.z();
        const double t_face = w.x() > 0.0 ? (edge_x_m - c.x()) / w.x() : -1.0;
        t = (c.x() + t_top * w.x() >= edge_x_m) ? t_top : t_face;
      }
      depth[static_cast<std::size_t>(v) * k.width + u] = static_cast<float>(t);
    }
  }
  return depth;
}

}  // namespace stride::testing::ground_camera
