#include "foothold/lip_foothold.h"

#include <gtest/gtest.h>

namespace stride::foothold {
namespace {

TEST(LipFoothold, FeedforwardHandComputed) {
  // default (0.38, 0.30), w_FF 0.2 s, v* (0.4, 0.1), omega* 0.3, lever (0.38, 0.30):
  // omega x r = (-0.09, 0.114); 0.2 * (0.31, 0.214) = (0.062, 0.0428)
  const Eigen::Vector2d r = FeedforwardFoothold({0.38, 0.30}, 0.2, {0.4, 0.1}, 0.3, {0.38, 0.30});
  EXPECT_NEAR(r.x(), 0.442, 1e-12);
  EXPECT_NEAR(r.y(), 0.3428, 1e-12);
}

TEST(LipFoothold, FeedbackSignAndMagnitude) {
  // sqrt(0.55 / 9.81) = 0.2367809...; faster than desired -> step further ahead
  const Eigen::Vector2d fb = FeedbackShift(1.0, 0.55, 9.81, {0.6, 0.0}, {0.4, 0.1});
  EXPECT_NEAR(fb.x(), 0.2 * 0.2367809, 1e-7);
  EXPECT_NEAR(fb.y(), -0.1 * 0.2367809, 1e-7);
  EXPECT_GT(fb.x(), 0.0);
  // gain scales linearly; no error -> no shift; hip below the plane -> no shift
  EXPECT_NEAR(FeedbackShift(2.0, 0.55, 9.81, {0.6, 0.0}, {0.4, 0.1}).x(), 2 * fb.x(), 1e-15);
  EXPECT_EQ(FeedbackShift(1.0, 0.55, 9.81, {0.4, 0.1}, {0.4, 0.1}).norm(), 0.0);
  EXPECT_EQ(FeedbackShift(1.0, -0.1, 9.81, {1.0, 1.0}, {0.0, 0.0}).norm(), 0.0);
}

TEST(LipFoothold, CombinedIsSum) {
  const Eigen::Vector2d r = DesiredFoothold({0.442, 0.3428}, {0.01, -0.02});
  EXPECT_NEAR(r.x(), 0.452, 1e-15);
  EXPECT_NEAR(r.y(), 0.3228, 1e-15);
}

}  // namespace
}  // namespace stride::foothold
