#include "sim/depth_models/stereo_noise.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

namespace stride::depth {
namespace {

hal::PinholeIntrinsics D435At424() { return hal::PinholeIntrinsics::FromFovy(424, 240, 58.0); }

struct Image {
  explicit Image(const hal::PinholeIntrinsics& k, float value = 0.0f)
      : width(k.width), height(k.height), data(static_cast<size_t>(k.width * k.height), value) {}
  hal::DepthImageView View() const { return {data.data(), width, height, width}; }
  hal::MutableDepthView Mutable() { return {data.data(), width, height, width}; }
  int width, height;
  std::vector<float> data;
};

// Fronto-parallel plane at depth z: the empirical depth sigma over many frames must
// match sigma_z = z^2 sigma_d / (f B) within 10 %.
TEST(StereoNoise, EmpiricalSigmaMatchesFormulaAt1To3m) {
  const hal::PinholeIntrinsics k = D435At424();
  StereoNoiseConfig config;
  config.seed = 42;
  for (double z : {1.0, 2.0, 3.0}) {
    Image ideal(k, static_cast<float>(z)), out(k);
    double sum = 0.0, sum2 = 0.0;
    long n = 0;
    for (int frame = 0; frame < 3; ++frame) {
      StereoNoiseStats stats;
      ASSERT_TRUE(ApplyStereoNoise(config, k, ideal.View(), out.Mutable(), frame, &stats));
      EXPECT_EQ(stats.dropped_grazing, 0);
      for (float zo : out.data) {
        if (zo <= 0.0f) continue;
        sum += zo - z;
        sum2 += (zo - z) * (zo - z);
        ++n;
      }
    }
    ASSERT_GT(n, 100000);
    const double mean = sum / n;
    const double sigma = std::sqrt(sum2 / n - mean * mean);
    const double expected = StereoDepthSigma(z, k.fx, config.baseline_m, config.sigma_disparity_px);
    EXPECT_NEAR(sigma / expected, 1.0, 0.10) << "z " << z << " sigma " << sigma;
    EXPECT_LT(std::abs(mean), 0.2 * expected) << "z " << z;  // no gross bias
  }
}

TEST(StereoNoise, DisparitiesAreQuantised) {
  const hal::PinholeIntrinsics k = D435At424();
  StereoNoiseConfig config;
  config.disparity_step_px = 0.25;
  Image ideal(k, 1.5f), out(k);
  ASSERT_TRUE(ApplyStereoNoise(config, k, ideal.View(), out.Mutable(), 0));
  const double fb = k.fx * config.baseline_m;
  int checked = 0;
  for (float z : out.data) {
    if (z <= 0.0f) continue;
    const double steps = fb / z / config.disparity_step_px;
    EXPECT_NEAR(steps, std::round(steps), 1e-3);
    ++checked;
  }
  EXPECT_GT(checked, 1000);
}

TEST(StereoNoise, SameSeedSameImageOtherFrameOtherImage) {
  const hal::PinholeIntrinsics k = D435At424();
  StereoNoiseConfig config;
  Image ideal(k, 2.0f), a(k), b(k), c(k);
  ApplyStereoNoise(config, k, ideal.View(), a.Mutable(), 7);
  ApplyStereoNoise(config, k, ideal.View(), b.Mutable(), 7);
  ApplyStereoNoise(config, k, ideal.View(), c.Mutable(), 8);
  EXPECT_EQ(a.data, b.data);
  EXPECT_NE(a.data, c.data);
}

TEST(StereoNoise, RangeLimits) {
  const hal::PinholeIntrinsics k = D435At424();
  StereoNoiseConfig config;
  config.sigma_disparity_px = 0.0;
  config.disparity_step_px = 0.0;
  Image ideal(k, 0.1f), out(k);
  // left half too close, right half fine, one column too far
  for (int v = 0; v < k.height; ++v) {
    for (int u = k.width / 2; u < k.width; ++u) ideal.data[v * k.width + u] = 1.0f;
    ideal.data[v * k.width + k.width - 1] = 20.0f;
  }
  StereoNoiseStats stats;
  ApplyStereoNoise(config, k, ideal.View(), out.Mutable(), 0, &stats);
  for (int v = 0; v < k.height; ++v) {
    EXPECT_EQ(out.data[v * k.width + 3], 0.0f);
    EXPECT_EQ(out.data[v * k.width + k.width - 1], 0.0f);
    EXPECT_NEAR(out.data[v * k.width + k.width - 5], 1.0f, 1e-5);
  }
  EXPECT_EQ(stats.dropped_range, k.height * (k.width / 2 + 1));
}

// A near box in front of a far wall: the second imager (at +B, to the right) cannot see
// the strip of wall just left of the box; its width is the disparity difference
// fB/z_near - fB/z_far (independent geometry, not the model's code path).
TEST(StereoNoise, StereoShadowLeftOfNearObject) {
  const hal::PinholeIntrinsics k = D435At424();
  StereoNoiseConfig config;
  config.sigma_disparity_px = 0.0;
  const float z_far = 3.0f, z_near = 0.6f;
  const int box_u0 = 200, box_u1 = 260;
  Image ideal(k, z_far), out(k);
  for (int v = 0; v < k.height; ++v)
    for (int u = box_u0; u < box_u1; ++u) ideal.data[v * k.width + u] = z_near;
  StereoNoiseStats stats;
  ApplyStereoNoise(config, k, ideal.View(), out.Mutable(), 0, &stats);
  const double fb = k.fx * config.baseline_m;
  const double shadow_px = fb / z_near - fb / z_far;  // about 14.4 px
  const double left_edge_px = fb / z_far;             // columns u < d are outside the right image
  const int v = k.height / 2;
  int shadow = 0, outside = 0;
  for (int u = 0; u < box_u0; ++u) {
    if (out.data[v * k.width + u] != 0.0f) continue;
    if (u < box_u0 - 30)
      ++outside;
    else
      ++shadow;
  }
  EXPECT_NEAR(shadow, shadow_px, 1.01);
  EXPECT_NEAR(outside, left_edge_px, 1.01);
  // the box itself and the wall right of it are seen
  for (int u = box_u0; u < k.width; ++u) EXPECT_GT(out.data[v * k.width + u], 0.0f) << u;
}

// Plane through the optical axis, tilted about the camera's x axis so that the ray at
// the image centre meets it at a known incidence angle.
Image TiltedPlane(const hal::PinholeIntrinsics& k, double incidence_deg, double z0) {
  Image img(k);
  const double a = incidence_deg * M_PI / 180.0;
  // plane normal n = (0, sin a, -cos a) in the camera frame (angle a to the optical axis)
  // through (0, 0, z0): n . p = -cos(a) z0
  const double ny = std::sin(a), nz = -std::cos(a);
  for (int v = 0; v < k.height; ++v) {
    for (int u = 0; u < k.width; ++u) {
      const double ry = (v - k.cy) / k.fy;
      const double denom = ny * ry + nz;
      const double z = nz * z0 / denom;
      img.data[v * k.width + u] = (denom < 0.0 && z > 0.0 && z < 50.0) ? z : 0.0f;
    }
  }
  return img;
}

TEST(StereoNoise, GrazingIncidenceDropsOut) {
  const hal::PinholeIntrinsics k = D435At424();
  StereoNoiseConfig config;
  config.max_range_m = 100.0;
  for (double incidence : {30.0, 86.0}) {
    Image ideal = TiltedPlane(k, incidence, 2.0), out(k);
    ApplyStereoNoise(config, k, ideal.View(), out.Mutable(), 0);
    // the centre row's rays meet the plane at the chosen incidence
    const int v = k.height / 2;
    int valid = 0;
    for (int u = k.width / 4; u < 3 * k.width / 4; ++u) valid += out.data[v * k.width + u] > 0;
    if (incidence < 70.0) {
      EXPECT_GT(valid, 0.95 * k.width / 2) << incidence;
    } else {
      EXPECT_EQ(valid, 0) << incidence;
    }
  }
}

TEST(StereoNoise, RejectsBadConfigAndSizes) {
  StereoNoiseConfig config;
  config.baseline_m = 0.0;
  EXPECT_THROW(ValidateStereoNoiseConfig(config), std::invalid_argument);
  const hal::PinholeIntrinsics k = D435At424();
  Image small(hal::PinholeIntrinsics::FromFovy(10, 10, 58.0)), out(k);
  EXPECT_FALSE(ApplyStereoNoise(StereoNoiseConfig{}, k, small.View(), out.Mutable(), 0));
}

}  // namespace
}  // namespace stride::depth
