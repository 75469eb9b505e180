#include "foothold/terrain_placement.h"

#include <gtest/gtest.h>

#include <cmath>

#include "step_edge_terrain.h"

namespace stride::foothold {
namespace {

using testing::GridStepTerrain;
using testing::StepEdgeTerrain;

TEST(TerrainPlacement, BlindKeepsThePlaneHeight) {
  const PlacedFoothold p = PlaceOnTerrain(nullptr, {0.5, 0.1, 0.02}, {0.5, 0.1}, 0.2, {});
  EXPECT_EQ(p.placement, TerrainPlacement::kBlind);
  EXPECT_EQ(p.p_world, Eigen::Vector3d(0.5, 0.1, 0.02));
}

TEST(TerrainPlacement, SafeCellTakesTheMapHeight) {
  const GridStepTerrain terrain(1.0, 0.05, 0.15);
  const PlacedFoothold before = PlaceOnTerrain(&terrain, {0.8, 0.0, 0.03}, {0.8, 0.0}, 0.2, {});
  EXPECT_EQ(before.placement, TerrainPlacement::kOnSafeCell);
  EXPECT_DOUBLE_EQ(before.p_world.z(), 0.0);
  const PlacedFoothold after = PlaceOnTerrain(&terrain, {1.2, 0.0, 0.03}, {1.2, 0.0}, 0.2, {});
  EXPECT_EQ(after.placement, TerrainPlacement::kOnSafeCell);
  EXPECT_DOUBLE_EQ(after.p_world.z(), 0.15);
  EXPECT_DOUBLE_EQ(after.p_world.x(), 1.2);
}

TEST(TerrainPlacement, UnsafeCellMovesToTheNearestSafeOneInsideTheDisc) {
  // band |x - 1| <= 0.055 unsafe; from x = 1.03 the nearest safe points are 0.025 away
  // (x > 1.055): ring 1 (0.02) holds none, ring 2 (0.04) holds (1.07, 0), direction 0
  const StepEdgeTerrain terrain(1.0, 0.055, 0.15);
  const PlacementParams params;
  const PlacedFoothold p = PlaceOnTerrain(&terrain, {1.03, 0.0, 0.07}, {1.03, 0.0}, 0.2, params);
  ASSERT_EQ(p.placement, TerrainPlacement::kMovedToSafe);
  const TerrainSample s = terrain.Sample(p.p_world.head<2>());
  EXPECT_TRUE(s.safe);
  EXPECT_DOUBLE_EQ(p.p_world.z(), s.height_m);
  EXPECT_NEAR(p.shift_m, 0.04, 1e-12);
  EXPECT_NEAR(p.p_world.x(), 1.07, 1e-12);
  EXPECT_NEAR(p.p_world.y(), 0.0, 1e-12);
}

TEST(TerrainPlacement, TheDiscLimitsTheSearch) {
  const StepEdgeTerrain terrain(1.0, 0.055, 0.15);
  // the disc around x = 0.98 with radius 0.03 holds no safe cell
  const PlacedFoothold p = PlaceOnTerrain(&terrain, {0.98, 0.0, 0.07}, {0.98, 0.0}, 0.03, {});
  EXPECT_EQ(p.placement, TerrainPlacement::kUnsafe);
  EXPECT_DOUBLE_EQ(p.p_world.x(), 0.98);
  // towards the far side only: the disc centre is on the step
  const PlacedFoothold q = PlaceOnTerrain(&terrain, {1.03, 0.0, 0.07}, {1.2, 0.0}, 0.16, {});
  ASSERT_EQ(q.placement, TerrainPlacement::kMovedToSafe);
  EXPECT_GT(q.p_world.x(), 1.055);
  EXPECT_DOUBLE_EQ(q.p_world.z(), 0.15);
}

TEST(TerrainPlacement, ClearanceKeepsTheFootCentreAwayFromAnUnsafeBand) {
  // band |x - 1| <= 0.055 unsafe; x = 1.07 is a safe cell only 1.5 cm from the band
  const StepEdgeTerrain terrain(1.0, 0.055, 0.15);
  PlacementParams params;
  params.clearance_m = 0.04;
  const PlacedFoothold p = PlaceOnTerrain(&terrain, {1.07, 0.0, 0.07}, {1.07, 0.0}, 0.2, params);
  ASSERT_EQ(p.placement, TerrainPlacement::kMovedToSafe);
  // every point within the clearance of the new centre is safe (checked densely, not only
  // at the 8 samples the placement looks at)
  for (int d = 0; d < 64; ++d) {
    const double a = 2.0 * M_PI * d / 64;
    EXPECT_TRUE(terrain.Sample(p.p_world.head<2>() + 0.039 * Eigen::Vector2d(std::cos(a), std::sin(a))).safe) << d;
  }
  EXPECT_NEAR(p.p_world.x(), 1.11, 1e-12);  // ring 2 (0.04), direction 0: 1.11 - 0.04 > 1.055
  // without the clearance the safe cell itself is kept
  EXPECT_EQ(PlaceOnTerrain(&terrain, {1.07, 0.0, 0.07}, {1.07, 0.0}, 0.2, {}).placement, TerrainPlacement::kOnSafeCell);
}

TEST(TerrainPlacement, WithoutRoomForTheClearanceTheCellsAloneDecide) {
  // the disc (radius 0.02 around x = 1.07) holds no point with 4 cm of safe terrain
  // around it, but x = 1.07 itself is safe: it is kept, not reported unsafe
  const StepEdgeTerrain terrain(1.0, 0.055, 0.15);
  PlacementParams params;
  params.clearance_m = 0.04;
  const PlacedFoothold kept = PlaceOnTerrain(&terrain, {1.07, 0.0, 0.07}, {1.07, 0.0}, 0.02, params);
  EXPECT_EQ(kept.placement, TerrainPlacement::kOnSafeCell);
  EXPECT_DOUBLE_EQ(kept.p_world.x(), 1.07);
  // an unsafe target with a safe cell but no clearance room in the disc moves to that cell
  const PlacedFoothold moved = PlaceOnTerrain(&terrain, {1.04, 0.0, 0.07}, {1.06, 0.0}, 0.025, params);
  ASSERT_EQ(moved.placement, TerrainPlacement::kMovedToSafe);
  EXPECT_TRUE(terrain.Sample(moved.p_world.head<2>()).safe);
  EXPECT_LE((moved.p_world.head<2>() - Eigen::Vector2d(1.06, 0.0)).norm(), 0.025 + 1e-12);
}

TEST(TerrainPlacement, TargetsAreFootCentresAboveTheSurface) {
  const StepEdgeTerrain terrain(1.0, 0.055, 0.15);
  PlacementParams params;
  params.foot_radius_m = 0.03;
  const PlacedFoothold on_top = PlaceOnTerrain(&terrain, {1.2, 0.0, 0.0}, {1.2, 0.0}, 0.2, params);
  EXPECT_DOUBLE_EQ(on_top.p_world.z(), 0.18);
  const PlacedFoothold moved = PlaceOnTerrain(&terrain, {1.03, 0.0, 0.0}, {1.03, 0.0}, 0.2, params);
  ASSERT_EQ(moved.placement, TerrainPlacement::kMovedToSafe);
  EXPECT_DOUBLE_EQ(moved.p_world.z(), 0.18);
}

TEST(TerrainPlacement, UnknownCellsKeepThePlaneHeightFlagged) {
  const GridStepTerrain terrain(1.0, 0.05, 0.15, 0.02, 50);  // 1 m x 1 m around the origin
  const PlacedFoothold p = PlaceOnTerrain(&terrain, {2.0, 0.0, 0.04}, {2.0, 0.0}, 0.2, {});
  EXPECT_EQ(p.placement, TerrainPlacement::kUnknownHeight);
  EXPECT_DOUBLE_EQ(p.p_world.z(), 0.04);
}

}  // namespace
}  // namespace stride::foothold
