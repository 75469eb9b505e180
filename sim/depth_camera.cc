#include "sim/depth_camera.h"

#include <cmath>
#include <opencv2/imgproc.hpp>
#include <stdexcept>

namespace stride::sim {
namespace {

// MuJoCo camera frame (looks along -z, y up) -> optical frame (z forward, y down):
// a rotation of 180 deg about x
void ToOptical(const mjtNum q_cam[4], std::array<double, 4>& q_optical) {
  const mjtNum flip[4] = {0, 1, 0, 0};
  mjtNum out[4];
  mju_mulQuat(out, q_cam, flip);
  for (int i = 0; i < 4; ++i) q_optical[i] = out[i];
}

}  // namespace

DepthCamera::DepthCamera(mjModel* model, const scenario::DepthCameraOptions& options, std::uint32_t seed)
    : options_(options), renderer_(model, /*sensor=*/true) {
  left_id_ = mj_name2id(model, mjOBJ_CAMERA, "depth_front");
  right_id_ = mj_name2id(model, mjOBJ_CAMERA, "depth_front_right");
  if (left_id_ < 0 || right_id_ < 0) {
    throw std::runtime_error("robot model lacks cameras depth_front / depth_front_right");
  }
  if (options.width > renderer_.max_width() || options.height > renderer_.max_height()) {
    throw std::runtime_error("depth image larger than the scene's offscreen buffer");
  }
  model->cam_fovy[left_id_] = options.fovy_deg;
  model->cam_fovy[right_id_] = options.fovy_deg;
  mjv_defaultCamera(&left_);
  left_.type = mjCAMERA_FIXED;
  left_.fixedcamid = left_id_;
  right_ = left_;
  right_.fixedcamid = right_id_;
  baseline_m_ = std::sqrt(std::pow(model->cam_pos[3 * right_id_] - model->cam_pos[3 * left_id_], 2) +
                          std::pow(model->cam_pos[3 * right_id_ + 1] - model->cam_pos[3 * left_id_ + 1], 2) +
                          std::pow(model->cam_pos[3 * right_id_ + 2] - model->cam_pos[3 * left_id_ + 2], 2));
  intrinsics_ = hal::PinholeIntrinsics::FromFovy(options.width, options.height, options.fovy_deg);
  noise_.baseline_m = baseline_m_;
  noise_.sigma_disparity_px = options.sigma_disparity_px;
  noise_.random_dropout_probability = options.random_dropout_probability;
  noise_.seed = seed;
  depth::ValidateStereoNoiseConfig(noise_);
  z_near_ = model->vis.map.znear * model->stat.extent;
  z_far_ = model->vis.map.zfar * model->stat.extent;
  const size_t n = static_cast<size_t>(options.width) * options.height;
  raw_.resize(n);
  ideal_.resize(n);
  rgb_.resize(3 * n);
}

void DepthCamera::RenderDepth(const mjModel* model, mjData* data, std::vector<float>& z) {
  renderer_.Render(model, data, &left_, options_.width, options_.height, nullptr, raw_.data());
  const double a = z_near_ * z_far_, b = z_far_ - z_near_;
  for (size_t i = 0; i < raw_.size(); ++i) {
    const double d = raw_[i];
    // the far plane means nothing was hit
    z[i] = d >= 1.0 - 1e-7 ? 0.0f : static_cast<float>(a / (z_far_ - d * b));
  }
}

cv::Mat DepthCamera::RenderGrey(const mjModel* model, mjData* data, mjvCamera* camera) {
  renderer_.Render(model, data, camera, options_.width, options_.height, rgb_.data(), nullptr);
  const cv::Mat rgb(options_.height, options_.width, CV_8UC3, rgb_.data());
  cv::Mat grey;
  cv::cvtColor(rgb, grey, cv::COLOR_RGB2GRAY);
  return grey;
}

void DepthCamera::Capture(const mjModel* model, mjData* data, hal::DepthFrameHeader& h, std::vector<float>& pixels) {
  // positions of the current state (mj_step leaves them one substep behind)
  mj_kinematics(model, data);
  mj_camlight(model, data);
  const size_t n = raw_.size();
  pixels.resize(n);
  switch (options_.model) {
    case hal::DepthModel::kSgbm: {
      const cv::Mat left = RenderGrey(model, data, &left_);
      const cv::Mat right = RenderGrey(model, data, &right_);
      const cv::Mat z = depth::ComputeSgbmDepth(sgbm_, intrinsics_, baseline_m_, left, right);
      for (size_t i = 0; i < n; ++i) pixels[i] = z.ptr<float>()[i];
      break;
    }
    case hal::DepthModel::kStereoNoise: {
      RenderDepth(model, data, ideal_);
      const hal::DepthImageView in{ideal_.data(), options_.width, options_.height, options_.width};
      const hal::MutableDepthView out{pixels.data(), options_.width, options_.height, options_.width};
      depth::ApplyStereoNoise(noise_, intrinsics_, in, out, frames_ + 1, &noise_stats_);
      break;
    }
    case hal::DepthModel::kIdeal: RenderDepth(model, data, pixels); break;
  }
  h.model = options_.model;
  ++frames_;
  next_frame_s_ += 1.0 / options_.rate_hz;
  h.sequence = frames_;
  h.stamp_ns = std::llround(data->time * 1e9);
  h.width = options_.width;
  h.height = options_.height;
  h.fx = intrinsics_.fx;
  h.fy = intrinsics_.fy;
  h.cx = intrinsics_.cx;
  h.cy = intrinsics_.cy;
  for (int i = 0; i < 3; ++i) h.p_base_camera[i] = model->cam_pos[3 * left_id_ + i];
  ToOptical(model->cam_quat + 4 * left_id_, h.quat_base_camera);
  h.truth_valid = 1;
  for (int i = 0; i < 3; ++i) h.p_world_camera_truth[i] = data->cam_xpos[3 * left_id_ + i];
  mjtNum q_world_cam[4];
  mju_mat2Quat(q_world_cam, data->cam_xmat + 9 * left_id_);
  ToOptical(q_world_cam, h.quat_world_camera_truth);
}

}  // namespace stride::sim
