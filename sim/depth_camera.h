// The robot's front depth camera in stride-sim: renders what the left imager sees
// (OSMesa, no multisampling or shadows) and turns it into what the sensor reports:
//   ideal        : the rendered depth, linearised from the 24-bit GL depth buffer:
//                  z = zn zf / (zf - d (zf - zn)), zn/zf = vis.map.znear/zfar * extent
//   stereo_noise : the ideal depth through depth_models/stereo_noise.h (disparity noise
//                  and quantisation, range limits, stereo shadow, grazing dropouts)
//   sgbm         : left and right grey images of the textured scene matched by OpenCV
//                  StereoSGBM (depth_models/sgbm.h), metric
// Frames are taken at rate_hz in simulated time. Each carries its timestamp, the
// intrinsics, the calibrated extrinsics (base -> optical frame) and, flagged as
// simulator truth, the camera's world pose. Not real-time code (it is the simulator's).
#pragma once

#include <mujoco/mujoco.h>

#include <opencv2/core.hpp>
#include <vector>

#include "hal/depth_image.h"
#include "hal/robot_types.h"
#include "scenarios/parser/scenario.h"
#include "sim/depth_models/sgbm.h"
#include "sim/depth_models/stereo_noise.h"
#include "sim/offscreen_renderer.h"

namespace stride::sim {

class DepthCamera {
 public:
  // Throws std::runtime_error if the model lacks the cameras or the offscreen buffer is
  // smaller than the image.
  DepthCamera(mjModel* model, const scenario::DepthCameraOptions& options, std::uint32_t seed);

  bool Due(double t) const { return t + 1e-9 >= next_frame_s_; }
  // Renders and converts one frame of the current state; `pixels` gets width*height values.
  void Capture(const mjModel* model, mjData* data, hal::DepthFrameHeader& header, std::vector<float>& pixels);
  const hal::PinholeIntrinsics& intrinsics() const { return intrinsics_; }
  const depth::StereoNoiseStats& last_noise_stats() const { return noise_stats_; }

 private:
  void RenderDepth(const mjModel* model, mjData* data, std::vector<float>& z);
  cv::Mat RenderGrey(const mjModel* model, mjData* data, mjvCamera* camera);

  scenario::DepthCameraOptions options_;
  OffscreenRenderer renderer_;
  mjvCamera left_, right_;
  int left_id_ = -1, right_id_ = -1;
  hal::PinholeIntrinsics intrinsics_;
  depth::StereoNoiseConfig noise_;
  depth::SgbmConfig sgbm_;
  double baseline_m_ = 0.05;
  double z_near_ = 0, z_far_ = 0;
  double next_frame_s_ = 0.0;
  std::uint64_t frames_ = 0;
  std::vector<float> raw_, ideal_;
  std::vector<std::uint8_t> rgb_;
  depth::StereoNoiseStats noise_stats_;
};

}  // namespace stride::sim
