#include "sim/depth_models/sgbm.h"

#include <opencv2/calib3d.hpp>
#include <stdexcept>
#include <string>

namespace stride::depth {

void ValidateSgbmConfig(const SgbmConfig& c) {
  auto fail = [](const std::string& m) { throw std::invalid_argument("sgbm: " + m); };
  if (c.num_disparities <= 0 || c.num_disparities % 16 != 0) {
    fail("num_disparities must be a positive multiple of 16 (e.g. 128)");
  }
  if (c.block_size < 1 || c.block_size % 2 == 0) fail("block_size must be odd and >= 1");
  if (c.p1 < 0 || c.p2 <= c.p1) fail("need 0 <= p1 < p2");
  if (c.uniqueness_ratio < 0 || c.uniqueness_ratio > 100) fail("uniqueness_ratio in [0,100]");
  if (!(c.min_range_m >= 0.0 && c.max_range_m > c.min_range_m)) {
    fail("need 0 <= min_range_m < max_range_m");
  }
}

cv::Mat ComputeSgbmDepth(const SgbmConfig& config, const hal::PinholeIntrinsics& k, double baseline_m,
                         const cv::Mat& left, const cv::Mat& right) {
  ValidateSgbmConfig(config);
  if (left.type() != CV_8UC1 || right.type() != CV_8UC1 || left.size() != right.size() || left.cols != k.width ||
      left.rows != k.height) {
    throw std::invalid_argument("sgbm: left and right must be CV_8UC1 images of the intrinsics' size");
  }
  if (!(baseline_m > 0.0)) throw std::invalid_argument("sgbm: baseline_m must be > 0");

  cv::Ptr<cv::StereoSGBM> sgbm = cv::StereoSGBM::create(
      config.min_disparity, config.num_disparities, config.block_size, config.p1, config.p2, config.disp12_max_diff,
      config.pre_filter_cap, config.uniqueness_ratio, config.speckle_window_size, config.speckle_range,
      config.full_dp ? cv::StereoSGBM::MODE_HH : cv::StereoSGBM::MODE_SGBM);
  cv::Mat disparity16;
  sgbm->compute(left, right, disparity16);  // CV_16S, 16 * d; invalid < min_disparity*16

  // depth = f B / d, kept metric
  cv::Mat depth(left.size(), CV_32F, cv::Scalar(0.0f));
  const double fb = k.fx * baseline_m;
  for (int v = 0; v < depth.rows; ++v) {
    const short* d_row = disparity16.ptr<short>(v);
    float* z_row = depth.ptr<float>(v);
    for (int u = 0; u < depth.cols; ++u) {
      const double d = d_row[u] / 16.0;
      if (d <= 0.0 || d_row[u] < config.min_disparity * 16) continue;
      const double z = fb / d;
      if (z >= config.min_range_m && z <= config.max_range_m) z_row[u] = static_cast<float>(z);
    }
  }
  return depth;
}

}  // namespace stride::depth
