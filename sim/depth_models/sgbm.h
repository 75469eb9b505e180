// Real stereo matching for simulation: metric depth from a rectified grey image pair
// with OpenCV's semi-global block matching (StereoSGBM).
//
// Inputs are the rectified left and right images (8-bit grey, same size) of a camera
// pair whose right imager sits at +baseline_m along the left optical x axis; the depth
// is for the left image: z = fx * B / d, with d the SGBM disparity (OpenCV returns
// 16 * d as CV_16S). Pixels without a valid disparity, or whose depth falls outside
// [min_range_m, max_range_m], are 0 ("no data"). The depth is kept metric: there is no
// normalisation or post filter that rescales disparities. The closest measurable depth
// is fx * B / (num_disparities - 1 + min_disparity).
//
// Not real-time safe (allocates; OpenCV may throw cv::Exception on bad input).
#pragma once

#include <opencv2/core.hpp>

#include "hal/depth_image.h"

namespace stride::depth {

struct SgbmConfig {
  int min_disparity = 0;      // [px]
  int num_disparities = 128;  // [px] multiple of 16
  int block_size = 5;         // [px] odd
  int p1 = 8 * 3 * 5 * 5;     // smoothness penalty for disparity changes of 1 px
  int p2 = 32 * 3 * 5 * 5;    // smoothness penalty for larger changes (> p1)
  int uniqueness_ratio = 15;  // [%]
  int disp12_max_diff = 1;    // [px] left-right consistency; < 0 disables
  int pre_filter_cap = 63;
  int speckle_window_size = 100;  // [px]; 0 disables speckle filtering
  int speckle_range = 2;          // [px] (in units of disparity, not 16 * disparity)
  bool full_dp = false;           // MODE_HH (full 8-path DP) instead of MODE_SGBM
  double min_range_m = 0.17;      // [m]
  double max_range_m = 10.0;      // [m]
};

// Throws std::invalid_argument with an actionable message when a field is out of range.
void ValidateSgbmConfig(const SgbmConfig& config);

// Depth [m] (CV_32F, left image size) from a rectified pair. Throws std::invalid_argument
// when the images are not 8-bit single channel of the intrinsics' size.
cv::Mat ComputeSgbmDepth(const SgbmConfig& config, const hal::PinholeIntrinsics& intrinsics, double baseline_m,
                         const cv::Mat& left_grey, const cv::Mat& right_grey);

}  // namespace stride::depth
