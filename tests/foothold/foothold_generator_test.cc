#include "foothold/foothold_generator.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <numbers>
#include <random>

#include "foothold/step_edge_terrain.h"
#include "foothold/terrain_placement.h"
#include "test_support/malloc_counter.h"

namespace stride::foothold {
namespace {

constexpr std::array<double, 4> kSx = {1, 1, -1, -1};
constexpr std::array<double, 4> kSy = {1, -1, 1, -1};
constexpr double kHipHeight = 0.55;

// Standing robot on flat ground z = 0, base at the origin, hips (HFE) at
// (+-0.36, +-0.19, 0.55), feet at the default footholds (+-0.38, +-0.30, 0).
FootholdInput StandingInput() {
  FootholdInput in;
  in.p_world_base = {0, 0, kHipHeight};
  for (int i = 0; i < 4; ++i) {
    in.p_world_hip[i] = {kSx[i] * 0.36, kSy[i] * 0.19, kHipHeight};
    in.p_world_foot_previous[i] = {kSx[i] * 0.38, kSy[i] * 0.30, 0.0};
    in.stance_duration_s[i] = 0.4;
  }
  return in;
}

FootholdConfig TestConfig() {
  FootholdConfig c;           // defaults: offset (0.02, 0.11), w_FF 0.5 T, w_FB 1 ...
  c.max_leg_length_m = 0.65;  // polygon radius 0.30 at h = 0.55 (cap): no clipping here
  // the thesis's edge parameters, which the expected values below are worked out for
  c.edge_sigma_m = 0.05;
  c.edge_peak_shift_m = 0.08;
  c.step_over_critical_distance_m = 0.12;
  c.step_over_distance_m = 0.12;
  c.edge_lookahead_m = 0.0;  // the thesis's search: previous -> desired foothold
  // the thesis's choice alone (the rules after Sec 3.3.3 have their own tests)
  c.max_pair_rise_m = 0.0;
  c.catch_up_pair_rise_m = 0.0;
  c.step_over_safe_landing = false;
  c.step_over_hysteresis_m = 0.0;
  c.step_over_latch_phase = 1.0;
  return c;
}

class FootholdGeneratorTest : public ::testing::Test {
 protected:
  void SetUp() override { generator_.Configure(TestConfig()); }
  FootholdGenerator generator_;
  FootholdOutput out_;
};

TEST_F(FootholdGeneratorTest, FlatGroundLipFootholdMatchesClosedForm) {
  FootholdInput in = StandingInput();
  in.v_world_base_desired = {0.4, 0.1, 0.0};
  in.v_world_base = in.v_world_base_desired;
  in.omega_world_base_desired = {0, 0, 0.3};
  ASSERT_EQ(generator_.Compute(in, nullptr, &out_), FootholdStatus::kOk);
  for (int i = 0; i < 4; ++i) {
    // r = r_Def + 0.5 * 0.4 s * (v* + omega* x r_Def), r_Def = (+-0.38, +-0.30)
    const double dx = kSx[i] * 0.38, dy = kSy[i] * 0.30;
    const double ex = dx + 0.2 * (0.4 - 0.3 * dy);
    const double ey = dy + 0.2 * (0.1 + 0.3 * dx);
    const LegFoothold& leg = out_.legs[i];
    EXPECT_NEAR(leg.p_world_foothold.x(), ex, 1e-9) << i;
    EXPECT_NEAR(leg.p_world_foothold.y(), ey, 1e-9) << i;
    EXPECT_NEAR(leg.p_world_foothold.z(), 0.0, 1e-12) << i;
    EXPECT_FALSE(leg.kinematic_limit_active);
    EXPECT_NEAR(leg.hip_height_m, kHipHeight, 1e-12);
    EXPECT_NEAR(leg.polygon_radius_m, 0.30, 1e-12);  // min(sqrt(0.65^2 - 0.55^2), 0.30)
    EXPECT_NEAR(leg.feedback_shift.norm(), 0.0, 1e-12);
  }
  // LF by hand: (0.442, 0.3428)
  EXPECT_NEAR(out_.legs[0].p_world_foothold.x(), 0.442, 1e-9);
  EXPECT_NEAR(out_.legs[0].p_world_foothold.y(), 0.3428, 1e-9);
}

TEST_F(FootholdGeneratorTest, FeedbackMovesEveryFootholdWithTheVelocityError) {
  FootholdInput in = StandingInput();
  in.v_world_base_desired = {0.3, 0.0, 0.0};
  in.v_world_base = {0.3, 0.0, 0.0};
  generator_.Compute(in, nullptr, &out_);
  const FootholdOutput nominal = out_;
  generator_.Reset();
  in.v_world_base = {0.5, -0.1, 0.0};  // 0.2 m/s too fast, drifting right
  generator_.Compute(in, nullptr, &out_);
  for (int i = 0; i < 4; ++i) {
    const Eigen::Vector3d shift = out_.legs[i].p_world_foothold - nominal.legs[i].p_world_foothold;
    EXPECT_NEAR(shift.x(), 0.2 * 0.2367809, 1e-7) << i;  // sqrt(0.55 / 9.81)
    EXPECT_NEAR(shift.y(), -0.1 * 0.2367809, 1e-7) << i;
  }
}

TEST_F(FootholdGeneratorTest, TiltedStanceFeetGiveFootholdsOnThePlane) {
  FootholdInput in = StandingInput();
  const double slope = 0.15;
  for (int i = 0; i < 4; ++i) {
    in.p_world_foot_previous[i].z() = slope * in.p_world_foot_previous[i].x();
    in.p_world_hip[i].z() = kHipHeight + slope * in.p_world_hip[i].x();
  }
  in.p_world_base.z() = kHipHeight;
  ASSERT_EQ(generator_.Compute(in, nullptr, &out_), FootholdStatus::kOk);
  const double c = 1.0 / std::sqrt(1.0 + slope * slope);  // plane x-axis (c, 0, slope c)
  for (int i = 0; i < 4; ++i) {
    const LegFoothold& leg = out_.legs[i];
    EXPECT_NEAR(leg.hip_height_m, kHipHeight, 1e-12);
    // at rest the foothold is the default one: under the hip along gravity plus the
    // offset along the tilted plane axes
    const double x = in.p_world_hip[i].x() + kSx[i] * 0.02 * c;
    EXPECT_NEAR(leg.p_world_foothold.x(), x, 1e-9) << i;
    EXPECT_NEAR(leg.p_world_foothold.y(), in.p_world_hip[i].y() + kSy[i] * 0.11, 1e-9) << i;
    EXPECT_NEAR(leg.p_world_foothold.z(), slope * x, 1e-9) << i;
  }
}

TEST_F(FootholdGeneratorTest, FootholdOnAStepEdgeIsPushedAway) {
  FootholdInput in = StandingInput();
  in.v_world_base_desired = {0.8, 0, 0};  // front LIP footholds at x = 0.38 + 0.16 = 0.54
  in.v_world_base = in.v_world_base_desired;
  const testing::StepEdgeTerrain terrain(0.54, 0.04, 0.15);
  ASSERT_EQ(generator_.Compute(in, &terrain, &out_), FootholdStatus::kOk);
  for (int i : {0, 1}) {  // front legs: 0.16 from the edge > d_crit -> eq 3.5
    const LegFoothold& leg = out_.legs[i];
    EXPECT_EQ(leg.correction, TerrainCorrection::kEdgeAvoidance);
    EXPECT_NEAR(leg.p_plane_desired.x(), 0.54, 1e-9);
    EXPECT_NEAR(leg.p_world_foothold.x(), 0.54 - 0.08, 1e-9);  // full peak shift back
    EXPECT_NEAR(leg.p_world_foothold.y(), kSy[i] * 0.30, 1e-9);
    EXPECT_LT(leg.p_world_foothold.x(), 0.54 - 0.04);  // outside the unsafe band
  }
  for (int i : {2, 3}) {  // hind legs do not reach the edge
    EXPECT_EQ(out_.legs[i].correction, TerrainCorrection::kNone);
    EXPECT_NEAR(out_.legs[i].p_world_foothold.x(), -0.38 + 0.16, 1e-9);
  }
}

TEST_F(FootholdGeneratorTest, FootCloseToTheEdgeStepsOverIt) {
  FootholdInput in = StandingInput();
  in.v_world_base_desired = {0.8, 0, 0};
  in.v_world_base = in.v_world_base_desired;
  const testing::StepEdgeTerrain terrain(0.46, 0.04, 0.15);  // 0.08 ahead of the front feet
  ASSERT_EQ(generator_.Compute(in, &terrain, &out_), FootholdStatus::kOk);
  for (int i : {0, 1}) {
    const LegFoothold& leg = out_.legs[i];
    EXPECT_EQ(leg.correction, TerrainCorrection::kStepOver);
    EXPECT_NEAR(leg.p_world_foothold.x(), 0.46 + 0.12, 1e-9);  // edge + w (eq 3.6)
    EXPECT_GT(leg.p_world_foothold.x(), 0.46 + 0.04);          // beyond the band
    EXPECT_FALSE(leg.kinematic_limit_active);
  }
  // without terrain knowledge the front feet would land inside the band
  generator_.Reset();
  generator_.Compute(in, nullptr, &out_);
  EXPECT_NEAR(out_.legs[0].p_world_foothold.x(), 0.54, 1e-9);
}

TEST_F(FootholdGeneratorTest, LookaheadPushesBackAFootholdJustShortOfAnEdge) {
  FootholdInput in = StandingInput();
  in.v_world_base_desired = {0.8, 0, 0};  // hind LIP footholds at x = -0.38 + 0.16 = -0.22
  in.v_world_base = in.v_world_base_desired;
  const testing::StepEdgeTerrain terrain(-0.13, 0.04, 0.15);  // unsafe band 5 cm past them
  ASSERT_EQ(generator_.Compute(in, &terrain, &out_), FootholdStatus::kOk);
  for (int i : {2, 3}) EXPECT_EQ(out_.legs[i].correction, TerrainCorrection::kNone) << "thesis search";
  FootholdConfig config = TestConfig();
  config.edge_lookahead_m = 0.10;
  generator_.Configure(config);
  generator_.Reset();
  ASSERT_EQ(generator_.Compute(in, &terrain, &out_), FootholdStatus::kOk);
  for (int i : {2, 3}) {
    const LegFoothold& leg = out_.legs[i];
    ASSERT_EQ(leg.correction, TerrainCorrection::kEdgeAvoidance);
    ASSERT_TRUE(leg.edge.found);
    // eq 3.4 with the peak 0.08 and sigma 0.05 at the distance of the desired foothold
    const double d = std::abs(leg.p_plane_desired.x() - leg.edge.p_world_edge.x());
    const double f = 0.08 * std::exp(-d * d / (2 * 0.05 * 0.05));
    EXPECT_NEAR(leg.p_world_foothold.x(), -0.22 - f, 1e-9);
    EXPECT_LT(leg.p_world_foothold.x(), -0.22);
  }
  EXPECT_THROW(
      {
        config.edge_lookahead_m = -0.1;
        generator_.Configure(config);
      },
      std::invalid_argument);
}

// A hind foot that a step-over put 0.11 m past an edge (here an unsafe band of 0.08 m
// with no height change) steps back towards its hip while the robot walks on: its desired
// foothold lies 0.06 m behind it, 0.01 m short of the band. The thesis's search (previous
// -> desired) finds nothing there; the lookahead, carried on past the desired foothold,
// found the band behind it and eq 3.6 stepped the foot back over the edge (the suite's
// 18 cm step up: down the step). It applies only along the commanded travel.
TEST_F(FootholdGeneratorTest, TheLookaheadDoesNotSearchAgainstTheCommandedTravel) {
  FootholdConfig config = TestConfig();
  config.edge_lookahead_m = 0.10;
  generator_.Configure(config);
  FootholdInput in = StandingInput();
  in.v_world_base_desired = {0.1, 0, 0};  // hind LIP footholds at x = -0.38 + 0.02 = -0.36
  in.v_world_base = in.v_world_base_desired;
  for (int i : {2, 3}) in.p_world_foot_previous[i].x() = -0.30;
  const testing::StepEdgeTerrain terrain(-0.41, 0.04, 0.0);  // band [-0.45, -0.37]
  ASSERT_EQ(generator_.Compute(in, &terrain, &out_), FootholdStatus::kOk);
  for (int i : {2, 3}) {
    const LegFoothold& leg = out_.legs[i];
    EXPECT_FALSE(leg.edge.found) << i;
    EXPECT_EQ(leg.correction, TerrainCorrection::kNone) << i;
    EXPECT_NEAR(leg.p_world_foothold.x(), -0.36, 1e-9) << i;
  }
  // a step back along the travel (walking backwards) still looks ahead: a band 0.02 m
  // behind the desired foothold pushes it forward (eq 3.4-3.5, the edge 0.16 m from the
  // previous foothold: beyond d_crit)
  in.v_world_base_desired = {-0.1, 0, 0};  // hind LIP footholds at x = -0.38 - 0.02 = -0.40
  in.v_world_base = in.v_world_base_desired;
  const testing::StepEdgeTerrain behind(-0.46, 0.04, 0.0);  // band [-0.50, -0.42]
  generator_.Reset();
  ASSERT_EQ(generator_.Compute(in, &behind, &out_), FootholdStatus::kOk);
  for (int i : {2, 3}) {
    EXPECT_EQ(out_.legs[i].correction, TerrainCorrection::kEdgeAvoidance) << i;
    EXPECT_NEAR(out_.legs[i].p_world_foothold.x(), -0.40 + 0.08 * std::exp(-0.06 * 0.06 / (2 * 0.05 * 0.05)), 1e-9)
        << i;
  }
  // without the lookahead: no correction
  config.edge_lookahead_m = 0.0;
  generator_.Configure(config);
  ASSERT_EQ(generator_.Compute(in, &behind, &out_), FootholdStatus::kOk);
  for (int i : {2, 3}) EXPECT_EQ(out_.legs[i].correction, TerrainCorrection::kNone) << i;
}

// Sec 3.3.3 at d_crit: the previous foothold 0.115 m / 0.125 m from the edge (d_crit 0.12)
// as the map's edge estimate moves by a centimetre. The thesis flips between eq 3.6 and
// eq 3.5 (footholds 0.2 m apart) every time; with the hysteresis a step keeps its choice
// until the distance leaves d_crit +- 0.03, and a new previous foothold decides afresh.
TEST_F(FootholdGeneratorTest, TheStepOverChoiceHasHysteresisAtTheCriticalDistance) {
  FootholdInput in = StandingInput();
  in.v_world_base_desired = {0.8, 0, 0};  // front LIP footholds at x = 0.54
  in.v_world_base = in.v_world_base_desired;
  auto front = [&](double x_edge) {
    const testing::StepEdgeTerrain terrain(x_edge, 0.04, 0.15);
    EXPECT_EQ(generator_.Compute(in, &terrain, &out_), FootholdStatus::kOk);
    EXPECT_EQ(out_.legs[0].correction, out_.legs[1].correction);
    EXPECT_TRUE(out_.legs[0].edge.found);
    return out_.legs[0].correction;
  };
  auto corrected_x = [&] { return out_.plane.PlanePointToWorld(out_.legs[0].p_plane_corrected).x(); };
  // the thesis (hysteresis 0): the choice follows the distance alone
  EXPECT_EQ(front(0.495), TerrainCorrection::kStepOver);
  EXPECT_NEAR(corrected_x(), 0.495 + 0.12, 1e-9);
  EXPECT_EQ(front(0.505), TerrainCorrection::kEdgeAvoidance);
  EXPECT_EQ(front(0.495), TerrainCorrection::kStepOver);

  FootholdConfig config = TestConfig();
  config.step_over_hysteresis_m = 0.03;
  generator_.Configure(config);
  EXPECT_EQ(front(0.495), TerrainCorrection::kStepOver);
  EXPECT_EQ(front(0.505), TerrainCorrection::kStepOver) << "0.125 < d_crit + 0.03";
  EXPECT_NEAR(corrected_x(), 0.505 + 0.12, 1e-9);
  EXPECT_EQ(front(0.525), TerrainCorrection::kStepOver) << "0.145 < d_crit + 0.03";
  EXPECT_EQ(front(0.56), TerrainCorrection::kEdgeAvoidance) << "0.18 > d_crit + 0.03";
  EXPECT_EQ(front(0.505), TerrainCorrection::kEdgeAvoidance) << "0.125 > d_crit - 0.03";
  EXPECT_EQ(front(0.495), TerrainCorrection::kEdgeAvoidance) << "0.115 > d_crit - 0.03";
  EXPECT_EQ(front(0.465), TerrainCorrection::kStepOver) << "0.085 < d_crit - 0.03";
  EXPECT_EQ(front(0.56), TerrainCorrection::kEdgeAvoidance);
  // the same foothold, slipped by 1 cm: still the same step
  for (int i : {0, 1}) in.p_world_foot_previous[i].x() = 0.39;
  EXPECT_EQ(front(0.505), TerrainCorrection::kEdgeAvoidance) << "0.115 > d_crit - 0.03";
  // a new previous foothold (3 cm on): the thesis's rule again
  for (int i : {0, 1}) in.p_world_foot_previous[i].x() = 0.42;
  EXPECT_EQ(front(0.535), TerrainCorrection::kStepOver) << "0.115 < d_crit";
  // ResetLeg forgets the choice too
  for (int i : {0, 1}) in.p_world_foot_previous[i].x() = 0.38;
  EXPECT_EQ(front(0.56), TerrainCorrection::kEdgeAvoidance);
  generator_.Reset();
  EXPECT_EQ(front(0.495), TerrainCorrection::kStepOver) << "0.115 < d_crit";
  EXPECT_THROW(
      {
        config.step_over_hysteresis_m = -0.01;
        generator_.Configure(config);
      },
      std::invalid_argument);
}

// The map's edge estimate jumps by 8 cm between two planner cycles of a front swing
// (previous foothold 0.38, edge at 0.56 then 0.48: 0.18 / 0.10 from it, d_crit 0.12).
// Before the latch phase the choice follows the map (the thesis's rule); from it on the
// swing keeps its last cycle's choice, in either direction; a new swing decides afresh.
TEST_F(FootholdGeneratorTest, LateInASwingSec333sChoiceIsKept) {
  FootholdConfig config = TestConfig();
  config.step_over_latch_phase = 0.5;
  generator_.Configure(config);
  FootholdInput in = StandingInput();
  in.v_world_base_desired = {0.8, 0, 0};  // front LIP footholds at x = 0.54
  in.v_world_base = in.v_world_base_desired;
  in.in_swing = {true, true, false, false};
  auto front = [&](double x_edge, double phase) {
    in.swing_phase = {phase, phase, 0.0, 0.0};
    const testing::StepEdgeTerrain terrain(x_edge, 0.04, 0.15);
    EXPECT_EQ(generator_.Compute(in, &terrain, &out_), FootholdStatus::kOk);
    return out_.legs[0].correction;
  };
  EXPECT_EQ(front(0.56, 0.2), TerrainCorrection::kEdgeAvoidance);
  EXPECT_EQ(front(0.48, 0.4), TerrainCorrection::kStepOver) << "early: the map decides";
  EXPECT_EQ(front(0.56, 0.45), TerrainCorrection::kEdgeAvoidance);
  EXPECT_EQ(front(0.48, 0.6), TerrainCorrection::kEdgeAvoidance) << "late: kept";
  EXPECT_EQ(out_.legs[0].edge_switch, EdgeSwitch::kSwingLatch);
  // the kept push-back is eq 3.5 for the new edge: f at the desired foothold's distance
  const double f = 0.08 * std::exp(-0.06 * 0.06 / (2 * 0.05 * 0.05));
  EXPECT_NEAR(out_.plane.PlanePointToWorld(out_.legs[0].p_plane_corrected).x(), 0.54 - f, 1e-9);
  EXPECT_EQ(front(0.48, 0.9), TerrainCorrection::kEdgeAvoidance);
  // the other way round: a step-over late in the swing stays one
  generator_.Reset();
  EXPECT_EQ(front(0.48, 0.55), TerrainCorrection::kStepOver);
  EXPECT_EQ(front(0.56, 0.7), TerrainCorrection::kStepOver) << "late: kept";
  EXPECT_NEAR(out_.plane.PlanePointToWorld(out_.legs[0].p_plane_corrected).x(), 0.56 + 0.12, 1e-9);
  // touch-down and a new step from another foothold: the rule decides again
  for (int i : {0, 1}) in.p_world_foot_previous[i].x() = 0.35;
  EXPECT_EQ(front(0.56, 0.7), TerrainCorrection::kEdgeAvoidance) << "0.21 > d_crit";
  // 1 turns the latch off
  config.step_over_latch_phase = 1.0;
  generator_.Configure(config);
  EXPECT_EQ(front(0.56, 0.7), TerrainCorrection::kEdgeAvoidance);
  EXPECT_EQ(front(0.46, 0.9), TerrainCorrection::kStepOver);
  EXPECT_THROW(
      {
        config.step_over_latch_phase = 1.5;
        generator_.Configure(config);
      },
      std::invalid_argument);
}

// Independent reference: minimiser of (x - t)' W (x - t) over the regular polygon with
// vertices c + r (cos 2 pi k / N, sin 2 pi k / N), by Euclidean projection in W^(1/2)
// coordinates onto the polygon's edges.
Eigen::Vector2d ProjectOntoPolygon(const Eigen::Vector2d& t, const Eigen::Vector2d& c, double r, int n,
                                   const Eigen::Vector2d& w) {
  const Eigen::Vector2d s = w.cwiseSqrt();
  const Eigen::Vector2d ts = s.cwiseProduct(t);
  bool inside = true;
  double best = INFINITY;
  Eigen::Vector2d best_p = ts;
  for (int k = 0; k < n; ++k) {
    const double a0 = 2 * std::numbers::pi * k / n, a1 = 2 * std::numbers::pi * (k + 1) / n;
    const Eigen::Vector2d v0 = s.cwiseProduct(c + r * Eigen::Vector2d(std::cos(a0), std::sin(a0)));
    const Eigen::Vector2d v1 = s.cwiseProduct(c + r * Eigen::Vector2d(std::cos(a1), std::sin(a1)));
    const Eigen::Vector2d e = v1 - v0, q = ts - v0;
    if (e.x() * q.y() - e.y() * q.x() < 0) inside = false;  // right of a ccw edge
    const double u = std::clamp(q.dot(e) / e.squaredNorm(), 0.0, 1.0);
    const Eigen::Vector2d p = v0 + u * e;
    if ((p - ts).norm() < best) {
      best = (p - ts).norm();
      best_p = p;
    }
  }
  if (inside) return t;
  return best_p.cwiseQuotient(s);
}

// The reach check: Sec 3.3.3 pushes the hind feet back from an edge 0.26 m ahead of them
// (beyond d_crit), which leaves them 0.68 m from their hips at the end of a long stance
// (limit 0.65); stepping over keeps them within [0.30, 0.65] all along: the step-over wins.
TEST_F(FootholdGeneratorTest, AnOutOfReachPushBackBecomesAStepOver) {
  FootholdInput in = StandingInput();
  in.v_world_base_desired = {0.8, 0, 0};
  in.v_world_base = in.v_world_base_desired;
  for (int i = 0; i < 4; ++i) {
    in.p_world_hip[i].z() = 0.58;
    in.stance_duration_s[i] = 0.6;  // w_FF 0.3 s: hind LIP footholds at -0.38 + 0.24 = -0.14
  }
  const testing::StepEdgeTerrain terrain(-0.12, 0.04, 0.15);
  // the distance a foothold keeps from its hip while the hip moves 0.48 m on
  auto worst_reach = [&](int i, const Eigen::Vector2d& p_plane) {
    const Eigen::Vector3d foot(p_plane.x(), p_plane.y(), terrain.Sample(p_plane).height_m);
    double worst = 0.0;
    for (int k = 0; k <= 100; ++k) {
      const Eigen::Vector3d hip = in.p_world_hip[i] + Eigen::Vector3d(0.48 * k / 100.0, 0, 0);
      worst = std::max(worst, (hip - foot).norm());
    }
    return worst;
  };
  FootholdConfig config = TestConfig();
  config.edge_reach_check = false;
  generator_.Configure(config);
  ASSERT_EQ(generator_.Compute(in, &terrain, &out_), FootholdStatus::kOk);
  for (int i : {2, 3}) {
    const LegFoothold& leg = out_.legs[i];
    EXPECT_EQ(leg.correction, TerrainCorrection::kEdgeAvoidance) << i;
    EXPECT_EQ(leg.edge_switch, EdgeSwitch::kNone);
    EXPECT_GT(worst_reach(i, leg.p_plane_corrected), 0.65) << i;  // out of reach
  }
  config.edge_reach_check = true;
  generator_.Configure(config);
  ASSERT_EQ(generator_.Compute(in, &terrain, &out_), FootholdStatus::kOk);
  for (int i : {2, 3}) {
    const LegFoothold& leg = out_.legs[i];
    EXPECT_EQ(leg.correction, TerrainCorrection::kStepOver) << i;
    EXPECT_EQ(leg.edge_switch, EdgeSwitch::kReachCheck);
    EXPECT_NEAR(leg.p_plane_corrected.x(), -0.12 + 0.12, 1e-9);  // edge + w (eq 3.6)
    EXPECT_LT(worst_reach(i, leg.p_plane_corrected), 0.65) << i;
  }
  for (int i : {0, 1}) {  // the front feet meet no edge
    EXPECT_EQ(out_.legs[i].correction, TerrainCorrection::kNone);
    EXPECT_EQ(out_.legs[i].edge_switch, EdgeSwitch::kNone);
  }
}

// A push-back that stays within reach is left alone (the thesis's rule decides).
TEST_F(FootholdGeneratorTest, AReachablePushBackIsKept) {
  FootholdInput in = StandingInput();
  in.v_world_base_desired = {0.8, 0, 0};  // front LIP footholds at 0.54, stance 0.4 s
  in.v_world_base = in.v_world_base_desired;
  const testing::StepEdgeTerrain terrain(0.54, 0.04, 0.15);
  FootholdConfig config = TestConfig();
  config.edge_reach_check = true;
  generator_.Configure(config);
  ASSERT_EQ(generator_.Compute(in, &terrain, &out_), FootholdStatus::kOk);
  for (int i : {0, 1}) {
    EXPECT_EQ(out_.legs[i].correction, TerrainCorrection::kEdgeAvoidance);
    EXPECT_EQ(out_.legs[i].edge_switch, EdgeSwitch::kNone);
  }
}

// Stairs with edges at -0.25, 0.05, 0.35, 0.65 (rise 0.15, run 0.30, bands +-0.04): the
// front feet stand on tread 2 (0.30 m), the hind feet on the ground; LIP footholds at
// 0.54 (front, past the 0.35 edge) and -0.25 (hind, just past the -0.25 edge).
class StairsFootholdTest : public FootholdGeneratorTest {
 protected:
  StairsFootholdTest() : stairs_(-0.25, 0.15, 0.30, 4, 0.04) {}
  FootholdInput StairsInput() const {
    FootholdInput in = StandingInput();
    in.v_world_base_desired = {0.8, 0, 0};
    in.v_world_base = in.v_world_base_desired;
    for (int i : {0, 1}) in.p_world_foot_previous[i] = {0.20, kSy[i] * 0.30, 0.30};
    for (int i : {2, 3}) in.p_world_foot_previous[i] = {-0.40, kSy[i] * 0.30, 0.0};
    // hips 0.55 m above the plane through the feet (slope 0.30 / 0.60)
    for (int i = 0; i < 4; ++i) in.p_world_hip[i].z() = 0.55 + 0.5 * (in.p_world_hip[i].x() + 0.40);
    return in;
  }
  Eigen::Vector3d Corrected(int i) const { return out_.plane.PlanePointToWorld(out_.legs[i].p_plane_corrected); }
  testing::StairsTerrain stairs_;
};

// A front step-over onto tread 3 would stand 0.45 m above the hind feet (limit 0.38): held
// on tread 2, short of the band with a foot's room; without the rule it steps over.
TEST_F(StairsFootholdTest, AStepOverTooFarAboveTheOtherPairIsHeldBeforeTheEdge) {
  FootholdConfig config = TestConfig();
  config.edge_rule = EdgeRule::kDesiredSide;
  generator_.Configure(config);
  ASSERT_EQ(generator_.Compute(StairsInput(), &stairs_, &out_), FootholdStatus::kOk);
  for (int i : {0, 1}) {
    EXPECT_EQ(out_.legs[i].correction, TerrainCorrection::kStepOver) << i;
    EXPECT_NEAR(stairs_.Height(Corrected(i).x()), 0.45, 1e-12) << i;
    EXPECT_NEAR(out_.legs[i].pair_rise_m, 0.45, 1e-12) << i;
  }
  config.max_pair_rise_m = 0.38;
  generator_.Configure(config);
  ASSERT_EQ(generator_.Compute(StairsInput(), &stairs_, &out_), FootholdStatus::kOk);
  for (int i : {0, 1}) {
    const LegFoothold& leg = out_.legs[i];
    EXPECT_EQ(leg.edge_switch, EdgeSwitch::kPairRiseHold) << i;
    EXPECT_EQ(leg.correction, TerrainCorrection::kEdgeAvoidance) << i;
    const double x = Corrected(i).x();
    EXPECT_NEAR(stairs_.Height(x), 0.30, 1e-12) << i;               // still on tread 2
    EXPECT_GE(x, 0.20 - 1e-9) << i;                                 // no step backwards
    EXPECT_LE(x, 0.35 - 0.04 - config.placement_clearance_m) << i;  // a foot's room before the band
    EXPECT_NEAR(leg.pair_rise_m, 0.30, 1e-12) << i;
  }
  // a larger hold margin keeps the held foot further short of the band (the shank's room
  // before the next riser), still without a step backwards
  config.hold_margin_m = 0.06;
  generator_.Configure(config);
  ASSERT_EQ(generator_.Compute(StairsInput(), &stairs_, &out_), FootholdStatus::kOk);
  const Eigen::Vector2d held_default[2] = {out_.legs[0].p_plane_corrected, out_.legs[1].p_plane_corrected};
  config.hold_margin_m = 0.09;
  generator_.Configure(config);
  ASSERT_EQ(generator_.Compute(StairsInput(), &stairs_, &out_), FootholdStatus::kOk);
  for (int i : {0, 1}) {
    ASSERT_EQ(out_.legs[i].edge_switch, EdgeSwitch::kPairRiseHold) << i;
    EXPECT_NEAR((out_.legs[i].p_plane_corrected - held_default[i]).norm(), 0.03, 1e-9) << i;  // along the step
    EXPECT_GE(Corrected(i).x(), 0.20 - 1e-9) << i;
    EXPECT_LT(Corrected(i).x(), out_.plane.PlanePointToWorld(held_default[i]).x()) << i;
  }
  for (int i : {2, 3}) {  // the hind step-over onto tread 1 rises 0.15 below the fronts: kept
    EXPECT_EQ(out_.legs[i].correction, TerrainCorrection::kStepOver) << i;
    EXPECT_EQ(out_.legs[i].edge_switch, EdgeSwitch::kNone) << i;
  }
}

// The hind feet, pushed back from their first edge (the thesis's rule: 0.15 m from it,
// beyond d_crit 0.12), would stay 0.30 m below the fronts (catch-up limit 0.25): they step
// over onto tread 1 instead, within their kinematic polygons.
TEST_F(StairsFootholdTest, APushedBackTrailingFootCatchesUp) {
  FootholdConfig config = TestConfig();
  generator_.Configure(config);
  ASSERT_EQ(generator_.Compute(StairsInput(), &stairs_, &out_), FootholdStatus::kOk);
  for (int i : {2, 3}) {
    EXPECT_EQ(out_.legs[i].correction, TerrainCorrection::kEdgeAvoidance) << i;
    EXPECT_NEAR(out_.legs[i].pair_rise_m, 0.30, 1e-12) << i;
  }
  config.max_pair_rise_m = 0.38;
  config.catch_up_pair_rise_m = 0.25;
  generator_.Configure(config);
  ASSERT_EQ(generator_.Compute(StairsInput(), &stairs_, &out_), FootholdStatus::kOk);
  for (int i : {2, 3}) {
    const LegFoothold& leg = out_.legs[i];
    EXPECT_EQ(leg.edge_switch, EdgeSwitch::kCatchUp) << i;
    EXPECT_EQ(leg.correction, TerrainCorrection::kStepOver) << i;
    EXPECT_NEAR(stairs_.Height(Corrected(i).x()), 0.15, 1e-12) << i;
    EXPECT_TRUE(stairs_.Sample(Corrected(i).head<2>()).safe) << i;
    EXPECT_TRUE(InsideKinematicPolygon(leg.p_plane_corrected, leg.p_plane_hip, leg.polygon_radius_m, 8)) << i;
  }
  // a catch-up out of reach is not taken: with L = 0.58 the polygons shrink to a radius of
  // sqrt(0.58^2 - 0.55^2) = 0.18 m around the hips, short of tread 1's safe part
  config.max_leg_length_m = 0.58;
  generator_.Configure(config);
  ASSERT_EQ(generator_.Compute(StairsInput(), &stairs_, &out_), FootholdStatus::kOk);
  for (int i : {2, 3}) {
    const LegFoothold& leg = out_.legs[i];
    EXPECT_NEAR(leg.polygon_radius_m, std::sqrt(0.58 * 0.58 - 0.55 * 0.55), 1e-9) << i;
    EXPECT_EQ(leg.edge_switch, EdgeSwitch::kNone) << i;
    EXPECT_EQ(leg.correction, TerrainCorrection::kEdgeAvoidance) << i;
  }
}

// A leg in swing keeps the pair rise rule's choice: held at lift-off, still held when the
// hind feet have climbed (the rule alone would now step over); free again in stance. A
// choice of Sec 3.3.3 alone is not kept (the next test).
TEST_F(StairsFootholdTest, ASwingKeepsThePairRuleChoice) {
  FootholdConfig config = TestConfig();
  config.edge_rule = EdgeRule::kDesiredSide;
  config.max_pair_rise_m = 0.38;
  generator_.Configure(config);
  FootholdInput in = StairsInput();
  in.in_swing = {true, false, false, false};
  ASSERT_EQ(generator_.Compute(in, &stairs_, &out_), FootholdStatus::kOk);
  ASSERT_EQ(out_.legs[0].edge_switch, EdgeSwitch::kPairRiseHold);
  for (int i : {2, 3}) in.p_world_foot_previous[i] = {-0.10, kSy[i] * 0.30, 0.15};  // tread 1
  ASSERT_EQ(generator_.Compute(in, &stairs_, &out_), FootholdStatus::kOk);
  EXPECT_EQ(out_.legs[0].edge_switch, EdgeSwitch::kSwingLatch);
  EXPECT_EQ(out_.legs[0].correction, TerrainCorrection::kEdgeAvoidance);
  EXPECT_NEAR(stairs_.Height(Corrected(0).x()), 0.30, 1e-12);
  EXPECT_EQ(out_.legs[1].correction, TerrainCorrection::kStepOver);  // RF, in stance, decides afresh
  in.in_swing[0] = false;
  ASSERT_EQ(generator_.Compute(in, &stairs_, &out_), FootholdStatus::kOk);
  EXPECT_EQ(out_.legs[0].correction, TerrainCorrection::kStepOver);
  EXPECT_NEAR(stairs_.Height(Corrected(0).x()), 0.45, 1e-12);
}

TEST_F(StairsFootholdTest, ASwingDoesNotKeepTheThesisChoice) {
  FootholdConfig config = TestConfig();
  config.edge_rule = EdgeRule::kDesiredSide;
  config.max_pair_rise_m = 0.38;
  generator_.Configure(config);
  FootholdInput in = StairsInput();
  in.in_swing = {false, false, true, true};
  ASSERT_EQ(generator_.Compute(in, &stairs_, &out_), FootholdStatus::kOk);
  ASSERT_EQ(out_.legs[2].correction, TerrainCorrection::kStepOver);  // desired just past the edge
  ASSERT_EQ(out_.legs[2].edge_switch, EdgeSwitch::kNone);
  for (int i : {2, 3}) in.p_world_hip[i].x() -= 0.02;  // desired -0.27: in the band, before the edge
  ASSERT_EQ(generator_.Compute(in, &stairs_, &out_), FootholdStatus::kOk);
  EXPECT_EQ(out_.legs[2].correction, TerrainCorrection::kEdgeAvoidance);
  EXPECT_EQ(out_.legs[2].edge_switch, EdgeSwitch::kNone);
}

// eq 3.6's point inside a band wider than w moves on to the first point with the
// placement clearance of safe terrain.
TEST_F(FootholdGeneratorTest, AStepOverLandsPastAWideBand) {
  FootholdInput in = StandingInput();
  in.v_world_base_desired = {0.8, 0, 0};  // front LIP footholds at 0.54
  in.v_world_base = in.v_world_base_desired;
  const testing::StepEdgeTerrain terrain(0.50, 0.10, 0.15);  // unsafe from 0.40 to 0.60
  FootholdConfig config = TestConfig();
  config.edge_rule = EdgeRule::kDesiredSide;
  generator_.Configure(config);
  ASSERT_EQ(generator_.Compute(in, &terrain, &out_), FootholdStatus::kOk);
  EXPECT_NEAR(out_.legs[0].p_plane_corrected.x(), 0.62, 1e-9);  // edge + w: 2 cm from the band
  config.step_over_safe_landing = true;
  generator_.Configure(config);
  ASSERT_EQ(generator_.Compute(in, &terrain, &out_), FootholdStatus::kOk);
  for (int i : {0, 1}) {
    const LegFoothold& leg = out_.legs[i];
    EXPECT_EQ(leg.correction, TerrainCorrection::kStepOver);
    // clearance 0.04 from the band's end 0.60, on the 2 cm search steps: 0.66
    EXPECT_NEAR(leg.p_plane_corrected.x(), 0.66, 1e-9) << i;
    EXPECT_NEAR(leg.step_over_advance_m, 0.04, 1e-9) << i;
    EXPECT_TRUE(SafeWithClearance(terrain, leg.p_plane_corrected, config.placement_clearance_m)) << i;
  }
}

TEST(FootholdQp, MatchesPolygonProjectionOnRandomTargets) {
  FootholdConfig config;
  config.corrected_weight = {1.0, 4.0};  // anisotropic: projection in the W-norm
  config.previous_weight = {0.1, 0.1};
  FootholdGenerator generator;
  generator.Configure(config);
  const Eigen::Vector2d w = config.corrected_weight + config.previous_weight;
  std::mt19937 rng(42);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  int clipped = 0, inside = 0;
  FootholdOutput out;
  for (int trial = 0; trial < 200; ++trial) {
    FootholdInput in = StandingInput();
    in.v_world_base_desired = {1.5 * u(rng), 1.0 * u(rng), 0};
    in.v_world_base = in.v_world_base_desired + Eigen::Vector3d(u(rng), u(rng), 0);
    in.omega_world_base_desired = {0, 0, u(rng)};
    generator.Reset();  // r_Prev = r_Corr: cost (x - t)' (W_Corr + W_Prev) (x - t)
    ASSERT_EQ(generator.Compute(in, nullptr, &out), FootholdStatus::kOk);
    for (int i = 0; i < 4; ++i) {
      const LegFoothold& leg = out.legs[i];
      // polygon: radius sqrt(0.6^2 - 0.55^2), around the hip straight below
      EXPECT_NEAR(leg.polygon_radius_m, std::sqrt(0.36 - 0.3025), 1e-12);
      EXPECT_LT((leg.p_plane_hip - Eigen::Vector2d(kSx[i] * 0.36, kSy[i] * 0.19)).norm(), 1e-12);
      const Eigen::Vector2d expected =
          ProjectOntoPolygon(leg.p_plane_corrected, leg.p_plane_hip, leg.polygon_radius_m, 8, w);
      EXPECT_LT((leg.p_plane_foothold - expected).norm(), 1e-7) << trial << " leg " << i;
      EXPECT_TRUE(InsideKinematicPolygon(leg.p_plane_foothold, leg.p_plane_hip, leg.polygon_radius_m, 8, 1e-9));
      const bool target_inside =
          InsideKinematicPolygon(leg.p_plane_corrected, leg.p_plane_hip, leg.polygon_radius_m, 8, 0.0);
      EXPECT_EQ(leg.kinematic_limit_active, !target_inside) << trial << " leg " << i;
      if (target_inside) {
        EXPECT_LT((leg.p_plane_foothold - leg.p_plane_corrected).norm(), 1e-12);
        ++inside;
      } else {
        ++clipped;
      }
    }
  }
  // the sample exercises both branches
  EXPECT_GT(clipped, 100);
  EXPECT_GT(inside, 100);
}

TEST_F(FootholdGeneratorTest, PreviousSolutionTermBlendsTowardsTheLastFoothold) {
  FootholdInput in = StandingInput();
  in.v_world_base_desired = {0.2, 0, 0};
  in.v_world_base = in.v_world_base_desired;
  generator_.Compute(in, nullptr, &out_);
  const FootholdOutput first = out_;
  in.v_world_base_desired = {0.4, 0, 0};  // targets move 0.04 ahead
  in.v_world_base = in.v_world_base_desired;
  generator_.Compute(in, nullptr, &out_);
  for (int i = 0; i < 4; ++i) {
    // (W_Corr t + W_Prev x_prev) / (W_Corr + W_Prev) = (1.0 t + 0.1 x_prev) / 1.1
    const double t = out_.legs[i].p_plane_corrected.x();
    const double prev = first.legs[i].p_world_foothold.x();
    EXPECT_NEAR(out_.legs[i].p_world_foothold.x(), (t + 0.1 * prev) / 1.1, 1e-9);
    EXPECT_NEAR(t - prev, 0.04, 1e-9);
  }
  generator_.ResetLeg(0);  // lift-off of LF: its new step is not pulled back
  const FootholdOutput second = out_;
  generator_.Compute(in, nullptr, &out_);
  EXPECT_NEAR(out_.legs[0].p_world_foothold.x(), out_.legs[0].p_plane_corrected.x(), 1e-12);
  const double t1 = out_.legs[1].p_plane_corrected.x();
  EXPECT_NEAR(out_.legs[1].p_world_foothold.x(), (t1 + 0.1 * second.legs[1].p_world_foothold.x()) / 1.1, 1e-9);
}

TEST_F(FootholdGeneratorTest, RejectsNonFiniteInputAndUnconfiguredUse) {
  FootholdInput in = StandingInput();
  in.v_world_base.x() = std::nan("");
  EXPECT_EQ(generator_.Compute(in, nullptr, &out_), FootholdStatus::kInvalidInput);
  FootholdGenerator unconfigured;
  EXPECT_EQ(unconfigured.Compute(StandingInput(), nullptr, &out_), FootholdStatus::kNotConfigured);
  EXPECT_THROW(
      {
        FootholdConfig bad;
        bad.polygon_num_edges = 2;
        unconfigured.Configure(bad);
      },
      std::invalid_argument);
}

TEST_F(FootholdGeneratorTest, ComputeDoesNotAllocate) {
  if (!stride::testing::kMallocCounterAvailable) GTEST_SKIP() << "malloc owned by the sanitizer";
  const testing::GridStepTerrain terrain(0.5, 0.04, 0.15);
  FootholdInput in = StandingInput();
  generator_.Compute(in, &terrain, &out_);
  std::size_t allocations = 0;
  int corrected = 0;
  {
    stride::testing::MallocCounter counter;
    for (int k = 0; k < 200; ++k) {
      in.v_world_base_desired = {0.01 * (k % 100), 0.002 * (k % 50) - 0.05, 0};
      in.v_world_base = in.v_world_base_desired + Eigen::Vector3d(0.003 * (k % 7), 0, 0);
      in.omega_world_base_desired.z() = 0.01 * (k % 30) - 0.15;
      generator_.Compute(in, &terrain, &out_);
      corrected += out_.legs[0].correction != TerrainCorrection::kNone;
    }
    allocations = counter.count();
  }
  EXPECT_EQ(allocations, 0u);
  EXPECT_GT(corrected, 0);  // the terrain path ran
  // the counter does see allocations
  static void* (*volatile allocate)(std::size_t) = std::malloc;
  stride::testing::MallocCounter counter;
  void* p = allocate(64);
  EXPECT_GE(counter.count(), 1u);
  std::free(p);
}

}  // namespace
}  // namespace stride::foothold
