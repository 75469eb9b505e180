// Helpers of the rendering tests: a generated scene loaded with the robot standing in
// it, and where a world point lands in the image of a free MuJoCo camera, computed
// from the camera's definition (mjvCamera: look-at point, azimuth, elevation,
// distance; the model's vertical field of view), not from MuJoCo's renderer.
#pragma once

#include <gtest/gtest.h>
#include <mujoco/mujoco.h>

#include <array>
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include "terrain_scenes/scene_generator.h"
#include "test_support/test_paths.h"

namespace stride::sim::testing {

struct LoadedScene {
  mjModel* m = nullptr;
  mjData* d = nullptr;
  // writes `params` into `dir`, loads it and stands the robot at (x, y)
  LoadedScene(const scenes::SceneParams& params, const std::string& dir, scenes::VideoLook look, double x = 0.0,
              double y = 0.0) {
    const std::string path =
        scenes::WriteScene(params, dir, stride::testing::SourcePath("models/anymal/anymal.xml"), look);
    char error[1000] = "";
    m = mj_loadXML(path.c_str(), nullptr, error, sizeof(error));
    EXPECT_NE(m, nullptr) << error;
    if (!m) return;
    d = mj_makeData(m);
    mj_resetDataKeyframe(m, d, mj_name2id(m, mjOBJ_KEY, "stand"));
    d->qpos[0] = x;
    d->qpos[1] = y;
    mj_forward(m, d);
  }
  ~LoadedScene() {
    if (d) mj_deleteData(d);
    if (m) mj_deleteModel(m);
  }
  LoadedScene(const LoadedScene&) = delete;
  LoadedScene& operator=(const LoadedScene&) = delete;
};

// pixel coordinates (u right, v down, pixel (i, j) covers [i, i+1) x [j, j+1)) and the
// depth along the viewing direction, m
struct Projection {
  double u = 0, v = 0, depth = 0;
};

inline Projection Project(const mjModel* m, const mjvCamera& cam, int width, int height,
                          const std::array<double, 3>& p_world) {
  const double az = cam.azimuth * M_PI / 180.0, el = cam.elevation * M_PI / 180.0;
  const std::array<double, 3> forward = {std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el)};
  const std::array<double, 3> up = {-std::sin(el) * std::cos(az), -std::sin(el) * std::sin(az), std::cos(el)};
  const std::array<double, 3> right = {forward[1] * up[2] - forward[2] * up[1], forward[2] * up[0] - forward[0] * up[2],
                                       forward[0] * up[1] - forward[1] * up[0]};
  double x = 0, y = 0, z = 0;
  for (int i = 0; i < 3; ++i) {
    const double q = p_world[i] - (cam.lookat[i] - cam.distance * forward[i]);
    x += q * right[i];
    y += q * up[i];
    z += q * forward[i];
  }
  const double f = 0.5 * height / std::tan(0.5 * m->vis.global.fovy * M_PI / 180.0);
  return {0.5 * width + f * x / z, 0.5 * height - f * y / z, z};
}

// metric depth from the GL depth buffer value (sim/depth_camera.h)
inline double LinearDepth(const mjModel* m, float d) {
  const double zn = m->vis.map.znear * m->stat.extent, zf = m->vis.map.zfar * m->stat.extent;
  return zn * zf / (zf - d * (zf - zn));
}

// mean RGB of the 3 x 3 pixels around `p` of a top-row-first RGB image
inline std::array<double, 3> MeanRgb(const std::vector<std::uint8_t>& rgb, int width, const Projection& p) {
  std::array<double, 3> sum{};
  const int u = static_cast<int>(std::floor(p.u)), v = static_cast<int>(std::floor(p.v));
  for (int dv = -1; dv <= 1; ++dv)
    for (int du = -1; du <= 1; ++du)
      for (int c = 0; c < 3; ++c) sum[c] += rgb[3 * (static_cast<size_t>(v + dv) * width + (u + du)) + c] / 9.0;
  return sum;
}

inline double ColourDistance(const std::array<double, 3>& a, const std::array<double, 3>& b) {
  return std::sqrt((a[0] - b[0]) * (a[0] - b[0]) + (a[1] - b[1]) * (a[1] - b[1]) + (a[2] - b[2]) * (a[2] - b[2]));
}

inline double Luminance(const std::array<double, 3>& c) { return 0.299 * c[0] + 0.587 * c[1] + 0.114 * c[2]; }

}  // namespace stride::sim::testing
