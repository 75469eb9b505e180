#include "sim/depth_models/sgbm.h"

#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>
#include <random>

namespace stride::depth {
namespace {

// A textured scene with known disparity: the right image is the left image resampled
// at u - d(u, v) (a fronto-parallel wall at z_far with a nearer panel at z_near).
TEST(Sgbm, RecoversMetricDepthOfKnownDisparity) {
  const hal::PinholeIntrinsics k = hal::PinholeIntrinsics::FromFovy(424, 240, 58.0);
  const double baseline = 0.05, fb = k.fx * baseline;
  // integer disparities (8 and 16 px): SGBM subpixel interpolation is biased (pixel
  // locking) by up to a few tenths of a pixel, which is a property of the matcher
  const double z_far = fb / 8.0, z_near = fb / 16.0;

  // texture defined on the right image's columns is not needed: we generate the left image
  // from a texture function and the right image from the same texture sampled at the
  // matching points, so that both see one scene
  std::mt19937 rng(3);
  cv::Mat texture(k.height, 3 * k.width, CV_32F);
  cv::randu(texture, 0.0, 255.0);
  cv::GaussianBlur(texture, texture, cv::Size(0, 0), 1.2);
  auto in_panel = [&](int u, int v) { return u >= 150 && u < 280 && v >= 60 && v < 180; };

  cv::Mat left(k.height, k.width, CV_8U), right(k.height, k.width, CV_8U);
  cv::Mat map_x(k.height, k.width, CV_32F), map_y(k.height, k.width, CV_32F);
  // left pixel u shows texture column u + offset; the right pixel u_r shows the scene
  // point whose left column is u_r + d
  const float offset = k.width;
  for (int v = 0; v < k.height; ++v)
    for (int u = 0; u < k.width; ++u) {
      map_x.at<float>(v, u) = u + offset;
      map_y.at<float>(v, u) = v;
    }
  cv::Mat left_f;
  cv::remap(texture, left_f, map_x, map_y, cv::INTER_LINEAR);
  left_f.convertTo(left, CV_8U);
  const double d_far = fb / z_far, d_near = fb / z_near;
  for (int v = 0; v < k.height; ++v)
    for (int u = 0; u < k.width; ++u) {
      // the near panel occludes the wall: take the panel if the right pixel sees it
      const double u_left_near = u + d_near;
      const bool sees_panel = in_panel(static_cast<int>(std::round(u_left_near)), v);
      map_x.at<float>(v, u) = (sees_panel ? u_left_near : u + d_far) + offset;
    }
  cv::Mat right_f;
  cv::remap(texture, right_f, map_x, map_y, cv::INTER_LINEAR);
  right_f.convertTo(right, CV_8U);

  SgbmConfig config;
  const cv::Mat depth = ComputeSgbmDepth(config, k, baseline, left, right);
  ASSERT_EQ(depth.type(), CV_32F);
  int good_far = 0, n_far = 0, good_near = 0, n_near = 0;
  for (int v = 20; v < k.height - 20; ++v)
    for (int u = config.num_disparities + 10; u < k.width - 10; ++u) {
      const float z = depth.at<float>(v, u);
      // panel interior, away from its borders
      if (u >= 160 && u < 270 && v >= 70 && v < 170) {
        ++n_near;
        good_near += std::abs(z - z_near) < 0.01 * z_near;
      } else if (!(u >= 130 && u < 290 && v >= 50 && v < 190)) {
        ++n_far;
        good_far += std::abs(z - z_far) < 0.02 * z_far;
      }
    }
  ASSERT_GT(n_near, 1000);
  ASSERT_GT(n_far, 1000);
  EXPECT_GT(good_near, 0.9 * n_near);
  EXPECT_GT(good_far, 0.9 * n_far);
}

TEST(Sgbm, RejectsBadInput) {
  const hal::PinholeIntrinsics k = hal::PinholeIntrinsics::FromFovy(64, 48, 58.0);
  cv::Mat grey(48, 64, CV_8U, cv::Scalar(0)), colour(48, 64, CV_8UC3);
  EXPECT_THROW(ComputeSgbmDepth(SgbmConfig{}, k, 0.05, colour, grey), std::invalid_argument);
  SgbmConfig bad;
  bad.num_disparities = 100;
  EXPECT_THROW(ComputeSgbmDepth(bad, k, 0.05, grey, grey), std::invalid_argument);
}

}  // namespace
}  // namespace stride::depth
