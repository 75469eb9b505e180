// Shared helpers for the perception tests: fuse ray-cast frames, compare to truth.
#pragma once

#include <cmath>
#include <vector>

#include "perception/elevation_map.h"
#include "ray_scene.h"
#include "sim/depth_models/stereo_noise.h"

namespace stride::perception::testing {

inline DepthFrameInput MakeInput(const std::vector<float>& depth, const Eigen::Isometry3d& T_odom_camera,
                                 const hal::PinholeIntrinsics& k, double time = 0.0) {
  DepthFrameInput in;
  in.depth = {depth.data(), k.width, k.height, k.width};
  in.intrinsics = k;
  in.timestamp_s = time;
  in.camera.T_odom_camera = T_odom_camera;
  return in;
}

// Fuses `frames` frames of the scene seen from a robot standing at T_world_base (the
// odom frame equals the world frame here: a perfect state estimate). With `noise` each
// frame gets its own stereo_noise realisation.
inline void FuseStanding(ElevationMap& map, const std::vector<float>& ideal, const Eigen::Isometry3d& T_world_base,
                         int frames, bool noise, std::uint64_t seed = 1) {
  const hal::PinholeIntrinsics k = FrontCameraIntrinsics();
  const Eigen::Isometry3d T_cam = T_world_base * FrontCameraInBase();
  map.Move(T_world_base.translation());
  std::vector<float> noisy(ideal.size());
  depth::StereoNoiseConfig noise_config;
  noise_config.seed = seed;
  for (int f = 0; f < frames; ++f) {
    const std::vector<float>* depth = &ideal;
    if (noise) {
      depth::ApplyStereoNoise(noise_config, k, {ideal.data(), k.width, k.height, k.width},
                              {noisy.data(), k.width, k.height, k.width}, f);
      depth = &noisy;
    }
    map.Fuse(MakeInput(*depth, T_cam, k, f / 15.0));
  }
}

struct HeightError {
  double rms = 0.0;
  double max_abs = 0.0;
  int cells = 0;  // compared cells
};

// RMS of (map height - true height at the cell centre) over valid cells whose footprint
// lies on one surface (cells straddling a height discontinuity have no single truth).
inline HeightError CompareToTruth(const ElevationMap& map, const RayScene& scene) {
  HeightError e;
  double sum2 = 0.0;
  const double res = map.resolution();
  for (int kx = map.min_index_x(); kx < map.min_index_x() + map.size_x(); ++kx) {
    for (int ky = map.min_index_y(); ky < map.min_index_y() + map.size_y(); ++ky) {
      if (!map.IsValid(kx, ky)) continue;
      if (scene.HeightSpread(kx * res, ky * res, res, 0.002) > 0.02) continue;  // 2 cm: steps, not slopes
      const Eigen::Vector2d c = map.CellCenter(kx, ky);
      const double err = map.Height(kx, ky) - scene.HeightAt(c.x(), c.y());
      sum2 += err * err;
      e.max_abs = std::max(e.max_abs, std::abs(err));
      ++e.cells;
    }
  }
  e.rms = e.cells > 0 ? std::sqrt(sum2 / e.cells) : 0.0;
  return e;
}

}  // namespace stride::perception::testing
