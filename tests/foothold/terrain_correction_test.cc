#include "foothold/terrain_correction.h"

#include <gtest/gtest.h>

#include <cmath>

namespace stride::foothold {
namespace {

EdgeCorrectionParams Params() {
  EdgeCorrectionParams p;
  p.sigma_m = 0.05;
  p.peak_shift_m = 0.08;
  p.critical_distance_m = 0.12;
  p.step_over_distance_m = 0.12;
  return p;
}

TEST(TerrainCorrection, NoEdgeLeavesFootholdUnchanged) {
  const auto c = CorrectFootholdForEdge({0, 0}, {0.3, 0.1}, false, {0.3, 0.1}, 0.3, Params());
  EXPECT_EQ(c.correction, TerrainCorrection::kNone);
  EXPECT_EQ(c.p_plane_corrected, Eigen::Vector2d(0.3, 0.1));
}

TEST(TerrainCorrection, FootholdOnTheEdgeIsPushedBackByThePeak) {
  const auto c = CorrectFootholdForEdge({0, 0}, {0.3, 0}, true, {0.3, 0}, 0.3, Params());
  EXPECT_EQ(c.correction, TerrainCorrection::kEdgeAvoidance);
  EXPECT_NEAR(c.p_plane_corrected.x(), 0.22, 1e-12);
  EXPECT_NEAR(c.p_plane_corrected.y(), 0.0, 1e-12);
  EXPECT_NEAR(c.shift_m, 0.08, 1e-12);
}

TEST(TerrainCorrection, GaussianShiftAlongStepDirection) {
  // desired 0.03 past the edge: f = 0.08 exp(-0.0009 / 0.005) = 0.08 * 0.8352702
  auto c = CorrectFootholdForEdge({0, 0}, {0.33, 0}, true, {0.30, 0}, 0.30, Params());
  EXPECT_NEAR(c.shift_m, 0.08 * 0.8352702, 1e-7);
  EXPECT_NEAR(c.p_plane_corrected.x(), 0.33 - 0.08 * 0.8352702, 1e-7);
  // diagonal step: r_hat = (0.6, 0.8)
  c = CorrectFootholdForEdge({0, 0}, {0.3, 0.4}, true, {0.3, 0.4}, 0.5, Params());
  EXPECT_NEAR(c.p_plane_corrected.x(), 0.3 - 0.08 * 0.6, 1e-12);
  EXPECT_NEAR(c.p_plane_corrected.y(), 0.4 - 0.08 * 0.8, 1e-12);
  // far from the edge the correction dies out: 0.08 exp(-8)
  c = CorrectFootholdForEdge({0, 0}, {0.5, 0}, true, {0.3, 0}, 0.3, Params());
  EXPECT_NEAR(c.shift_m, 0.08 * std::exp(-8.0), 1e-12);
}

TEST(TerrainCorrection, CorrectionIsContinuousInTheDesiredFoothold) {
  double last = CorrectFootholdForEdge({0, 0}, {0.2, 0}, true, {0.3, 0}, 0.3, Params()).p_plane_corrected.x();
  for (double x = 0.2005; x < 0.5; x += 0.0005) {
    const double now = CorrectFootholdForEdge({0, 0}, {x, 0}, true, {0.3, 0}, 0.3, Params()).p_plane_corrected.x();
    EXPECT_LT(std::abs(now - last), 0.002) << x;
    last = now;
  }
}

TEST(TerrainCorrection, WithinCriticalDistanceStepsOverTheEdge) {
  // previous foothold 0.10 before the edge (< d_crit 0.12): land 0.12 beyond it
  const auto c = CorrectFootholdForEdge({0, 0}, {0.15, 0}, true, {0.10, 0}, 0.10, Params());
  EXPECT_EQ(c.correction, TerrainCorrection::kStepOver);
  EXPECT_NEAR(c.p_plane_corrected.x(), 0.22, 1e-12);
  EXPECT_NEAR(c.p_plane_corrected.y(), 0.0, 1e-12);
  // just outside d_crit the Gaussian rule applies instead
  const auto far = CorrectFootholdForEdge({0, 0}, {0.15, 0}, true, {0.13, 0}, 0.13, Params());
  EXPECT_EQ(far.correction, TerrainCorrection::kEdgeAvoidance);
  EXPECT_LT(far.p_plane_corrected.x(), 0.13);
}

TEST(TerrainCorrection, DesiredSideRuleStepsOverOnlyADesiredFootholdPastTheEdge) {
  EdgeCorrectionParams p = Params();
  p.rule = EdgeRule::kDesiredSide;
  // previous foothold 0.05 before the edge (the thesis rule would step over), desired
  // still short of it: pushed back, f = 0.08 exp(-0.02^2 / 0.005)
  auto c = CorrectFootholdForEdge({0.05, 0}, {0.08, 0}, true, {0.10, 0}, 0.05, p);
  EXPECT_EQ(c.correction, TerrainCorrection::kEdgeAvoidance);
  EXPECT_NEAR(c.p_plane_corrected.x(), 0.08 - 0.08 * std::exp(-0.0004 / 0.005), 1e-12);
  // the same previous foothold with the desired one 0.01 past the edge: over it
  c = CorrectFootholdForEdge({0.05, 0}, {0.11, 0}, true, {0.10, 0}, 0.05, p);
  EXPECT_EQ(c.correction, TerrainCorrection::kStepOver);
  EXPECT_NEAR(c.p_plane_corrected.x(), 0.22, 1e-12);
  // previous foothold far from the edge (the thesis rule would push back), desired past it
  c = CorrectFootholdForEdge({-0.5, 0}, {0.15, 0}, true, {0.10, 0}, 0.60, p);
  EXPECT_EQ(c.correction, TerrainCorrection::kStepOver);
  EXPECT_NEAR(c.p_plane_corrected.x(), 0.22, 1e-12);
  // the choice flips exactly where the desired foothold crosses the edge
  for (double x = -0.05; x <= 0.05; x += 0.01) {
    c = CorrectFootholdForEdge({-0.3, 0}, {0.10 + x, 0}, true, {0.10, 0}, 0.40, p);
    EXPECT_EQ(c.correction, x > 1e-9 ? TerrainCorrection::kStepOver : TerrainCorrection::kEdgeAvoidance) << x;
  }
  EXPECT_STREQ(ToString(EdgeRule::kDesiredSide), "desired_side");
}

TEST(TerrainCorrection, StepOverBiasMovesEitherRulesThreshold) {
  // previous_distance, d_crit 0.12: the previous foothold 0.13 from the edge pushes back,
  // unless the bias favours the step-over by more than 0.01
  const EdgeCorrectionParams p = Params();
  EXPECT_EQ(CorrectFootholdForEdge({0, 0}, {0.15, 0}, true, {0.13, 0}, 0.13, p).correction,
            TerrainCorrection::kEdgeAvoidance);
  auto c = CorrectFootholdForEdge({0, 0}, {0.15, 0}, true, {0.13, 0}, 0.13, p, 0.03);
  EXPECT_EQ(c.correction, TerrainCorrection::kStepOver);
  EXPECT_NEAR(c.p_plane_corrected.x(), 0.13 + 0.12, 1e-12);  // eq 3.6
  EXPECT_EQ(CorrectFootholdForEdge({0, 0}, {0.15, 0}, true, {0.13, 0}, 0.13, p, 0.005).correction,
            TerrainCorrection::kEdgeAvoidance);
  // 0.10 from it steps over, unless the bias favours the push-back by more than 0.02
  EXPECT_EQ(CorrectFootholdForEdge({0, 0}, {0.15, 0}, true, {0.10, 0}, 0.10, p, -0.015).correction,
            TerrainCorrection::kStepOver);
  c = CorrectFootholdForEdge({0, 0}, {0.15, 0}, true, {0.10, 0}, 0.10, p, -0.03);
  EXPECT_EQ(c.correction, TerrainCorrection::kEdgeAvoidance);
  EXPECT_NEAR(c.p_plane_corrected.x(), 0.15 - 0.08 * std::exp(-0.05 * 0.05 / 0.005), 1e-12);  // eq 3.4-3.5
  // desired_side: the desired foothold 0.01 past the edge steps over, unless the bias
  // favours the push-back by more than 0.01; 0.01 short of it pushes back, unless ...
  EdgeCorrectionParams q = Params();
  q.rule = EdgeRule::kDesiredSide;
  EXPECT_EQ(CorrectFootholdForEdge({-0.3, 0}, {0.11, 0}, true, {0.10, 0}, 0.40, q, -0.005).correction,
            TerrainCorrection::kStepOver);
  EXPECT_EQ(CorrectFootholdForEdge({-0.3, 0}, {0.11, 0}, true, {0.10, 0}, 0.40, q, -0.03).correction,
            TerrainCorrection::kEdgeAvoidance);
  EXPECT_EQ(CorrectFootholdForEdge({-0.3, 0}, {0.09, 0}, true, {0.10, 0}, 0.40, q, 0.005).correction,
            TerrainCorrection::kEdgeAvoidance);
  EXPECT_EQ(CorrectFootholdForEdge({-0.3, 0}, {0.09, 0}, true, {0.10, 0}, 0.40, q, 0.03).correction,
            TerrainCorrection::kStepOver);
}

}  // namespace
}  // namespace stride::foothold
