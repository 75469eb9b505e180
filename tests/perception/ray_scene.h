// Test helper: a small MuJoCo scene as independent ground truth. Depth images are cast
// with mj_ray from a camera at the ANYmal front-camera pose; heights come from vertical
// rays. Nothing here uses the code under test.
#pragma once

#include <mujoco/mujoco.h>

#include <Eigen/Geometry>
#include <string>
#include <vector>

#include "hal/depth_image.h"

namespace stride::perception::testing {

class RayScene {
 public:
  explicit RayScene(const std::string& mjcf);
  ~RayScene();
  RayScene(const RayScene&) = delete;
  RayScene& operator=(const RayScene&) = delete;

  // Planar depth image [m] (0 = no hit) for the optical-frame camera pose.
  std::vector<float> RenderDepth(const Eigen::Isometry3d& T_world_camera, const hal::PinholeIntrinsics& k) const;
  // Terrain height at (x, y) [m]; -inf where nothing is below.
  double HeightAt(double x, double y) const;
  // max - min height over the cell's footprint grown by `margin` (corners and centre)
  double HeightSpread(double x0, double y0, double size, double margin) const;

 private:
  mjModel* model_ = nullptr;
  mjData* data_ = nullptr;
};

// ANYmal C front camera (left IR imager) in the base frame, optical axes
// (x right, y down, z forward): base (0.48373, 0.0175, -0.04195), pitched 30 deg down.
Eigen::Isometry3d FrontCameraInBase();
// Base standing at (x, y) with heading yaw and height 0.559 m (camera about 0.517 m).
Eigen::Isometry3d StandingBase(double x, double y, double yaw = 0.0);
// 424 x 240, fovy 58 deg.
hal::PinholeIntrinsics FrontCameraIntrinsics();

// MJCF scenes
std::string FlatScene();
// floor plus a box step of `height` whose front face is the plane x = edge_x
std::string StepScene(double edge_x, double height);
// plane tilted by `deg` about y, rising along +x, through (x0, 0, 0)
std::string InclineScene(double deg, double x0);
// floor plus extra geoms (MJCF snippet inside worldbody)
std::string FloorWith(const std::string& geoms);

}  // namespace stride::perception::testing
