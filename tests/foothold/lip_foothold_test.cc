#include "foothold/lip_foothold.h"

#include <gtest/gtest.h>

#include <cmath>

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

// The COM state (x, v) after t_s of a linear inverted pendulum of height h over a fixed
// pivot p: x'' = g / h (x - p), integrated with RK4 (the truth the test checks against).
void IntegrateLip(double h, double g, const Eigen::Vector2d& p, double t_s, Eigen::Vector2d* x, Eigen::Vector2d* v) {
  constexpr double kDt = 1e-4;
  const double w2 = g / h;
  const int steps = static_cast<int>(std::lround(t_s / kDt));
  for (int k = 0; k < steps; ++k) {
    const Eigen::Vector2d k1x = *v, k1v = w2 * (*x - p);
    const Eigen::Vector2d k2x = *v + 0.5 * kDt * k1v, k2v = w2 * (*x + 0.5 * kDt * k1x - p);
    const Eigen::Vector2d k3x = *v + 0.5 * kDt * k2v, k3v = w2 * (*x + 0.5 * kDt * k2x - p);
    const Eigen::Vector2d k4x = *v + kDt * k3v, k4v = w2 * (*x + kDt * k3x - p);
    *x += kDt / 6.0 * (k1x + 2.0 * k2x + 2.0 * k3x + k4x);
    *v += kDt / 6.0 * (k1v + 2.0 * k2v + 2.0 * k3v + k4v);
  }
}

TEST(LipFoothold, UnitFeedbackIsTheCapturePoint) {
  // A pendulum pushed to (0.3, 0.5) m/s while standing still is wanted (v* = 0): with
  // w_FB = 1 the shift of eq 3.2 from under the COM is the LIP's capture point, where the
  // COM comes to rest; a step 10 % short or long does not stop it (it falls back / on).
  const double h = 0.45, g = 9.81;
  const Eigen::Vector2d v0(0.3, 0.5), v_des(0.0, 0.0);
  auto final_state = [&](double gain, Eigen::Vector2d* x, Eigen::Vector2d* v) {
    *x = Eigen::Vector2d::Zero();
    *v = v0;
    IntegrateLip(h, g, FeedbackShift(gain, h, g, v0, v_des), 1.5, x, v);
  };
  Eigen::Vector2d x, v;
  final_state(1.0, &x, &v);
  const Eigen::Vector2d capture = FeedbackShift(1.0, h, g, v0, v_des);
  EXPECT_LT((x - capture).norm(), 1e-3);
  EXPECT_LT(v.norm(), 1e-2);
  final_state(0.9, &x, &v);  // short: the COM passes the foot and runs away ahead of it
  EXPECT_GT(v.dot(v0), 0.3);
  final_state(1.1, &x, &v);  // long: it stops before the foot and falls back
  EXPECT_LT(v.dot(v0), -0.3);
}

TEST(LipFoothold, CombinedIsSum) {
  const Eigen::Vector2d r = DesiredFoothold({0.442, 0.3428}, {0.01, -0.02});
  EXPECT_NEAR(r.x(), 0.452, 1e-15);
  EXPECT_NEAR(r.y(), 0.3228, 1e-15);
}

}  // namespace
}  // namespace stride::foothold
