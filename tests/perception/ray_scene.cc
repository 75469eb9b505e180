#include "ray_scene.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <stdexcept>

namespace stride::perception::testing {

RayScene::RayScene(const std::string& mjcf) {
  char error[1000] = "";
  auto vfs = std::make_unique<mjVFS>();  // about 2 MB: not on the stack
  mj_defaultVFS(vfs.get());
  mj_makeEmptyFileVFS(vfs.get(), "scene.xml", static_cast<int>(mjcf.size()));
  const int index = mj_findFileVFS(vfs.get(), "scene.xml");
  std::copy(mjcf.begin(), mjcf.end(), static_cast<char*>(vfs->filedata[index]));
  model_ = mj_loadXML("scene.xml", vfs.get(), error, sizeof(error));
  mj_deleteVFS(vfs.get());
  if (model_ == nullptr) throw std::runtime_error(std::string("MJCF: ") + error);
  data_ = mj_makeData(model_);
  mj_forward(model_, data_);
}

RayScene::~RayScene() {
  mj_deleteData(data_);
  mj_deleteModel(model_);
}

std::vector<float> RayScene::RenderDepth(const Eigen::Isometry3d& T, const hal::PinholeIntrinsics& k) const {
  std::vector<float> depth(static_cast<size_t>(k.width) * k.height, 0.0f);
  const Eigen::Vector3d o = T.translation();
  const mjtNum pnt[3] = {o.x(), o.y(), o.z()};
  int geomid = -1;
  for (int v = 0; v < k.height; ++v) {
    for (int u = 0; u < k.width; ++u) {
      // with vec = R (x', y', 1) the ray parameter is the planar depth
      const Eigen::Vector3d dir = T.linear() * Eigen::Vector3d((u - k.cx) / k.fx, (v - k.cy) / k.fy, 1.0);
      const mjtNum vec[3] = {dir.x(), dir.y(), dir.z()};
      const mjtNum x = mj_ray(model_, data_, pnt, vec, nullptr, 1, -1, &geomid);
      if (x > 0.0) depth[static_cast<size_t>(v) * k.width + u] = static_cast<float>(x);
    }
  }
  return depth;
}

double RayScene::HeightAt(double x, double y) const {
  const mjtNum pnt[3] = {x, y, 20.0};
  const mjtNum vec[3] = {0.0, 0.0, -1.0};
  int geomid = -1;
  const mjtNum d = mj_ray(model_, data_, pnt, vec, nullptr, 1, -1, &geomid);
  return d < 0.0 ? -std::numeric_limits<double>::infinity() : 20.0 - d;
}

double RayScene::HeightSpread(double x0, double y0, double size, double margin) const {
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (double fx : {-margin, 0.5 * size, size + margin}) {
    for (double fy : {-margin, 0.5 * size, size + margin}) {
      const double h = HeightAt(x0 + fx, y0 + fy);
      lo = std::min(lo, h);
      hi = std::max(hi, h);
    }
  }
  return hi - lo;
}

Eigen::Isometry3d FrontCameraInBase() {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  Eigen::Matrix3d R;
  R.col(0) << 0.0, -1.0, 0.0;                    // image right
  R.col(1) << -0.5, 0.0, -std::sqrt(3.0) / 2.0;  // image down
  R.col(2) << std::sqrt(3.0) / 2.0, 0.0, -0.5;   // optical axis, 30 deg down
  T.linear() = R;
  T.translation() << 0.48373, 0.0175, -0.04195;
  return T;
}

Eigen::Isometry3d StandingBase(double x, double y, double yaw) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  T.translation() << x, y, 0.559;
  return T;
}

hal::PinholeIntrinsics FrontCameraIntrinsics() { return hal::PinholeIntrinsics::FromFovy(424, 240, 58.0); }

std::string FloorWith(const std::string& geoms) {
  return "<mujoco><worldbody><geom type='plane' size='20 20 0.1'/>" + geoms + "</worldbody></mujoco>";
}

std::string FlatScene() { return FloorWith(""); }

std::string StepScene(double edge_x, double height) {
  const double half_len = 1.5;
  return FloorWith("<geom type='box' size='" + std::to_string(half_len) + " 3 " + std::to_string(0.5 * height) +
                   "' pos='" + std::to_string(edge_x + half_len) + " 0 " + std::to_string(0.5 * height) + "'/>");
}

std::string InclineScene(double deg, double x0) {
  return "<mujoco><worldbody><geom type='plane' size='20 20 0.1' pos='" + std::to_string(x0) + " 0 0' euler='0 " +
         std::to_string(-deg) + " 0'/></worldbody></mujoco>";
}

}  // namespace stride::perception::testing
