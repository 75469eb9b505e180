// The map's drift correction from the stance feet on maps fused from ray-cast scenes
// (MuJoCo's mj_ray is the truth): a known offset between the feet and the map is
// recovered, a swing foot and a foot at an edge are ignored, the rate is bounded, and the
// update does not allocate.
#include "perception/map_drift_correction.h"

#include <gtest/gtest.h>

#include <cmath>

#include "perception_test_util.h"
#include "test_support/malloc_counter.h"

namespace stride::perception {
namespace {

using testing::FrontCameraIntrinsics;
using testing::FuseStanding;
using testing::RayScene;
using testing::StandingBase;

constexpr double kFrameS = 1.0 / 15.0;  // depth frames at 15 Hz
constexpr std::uint8_t kAllStance = 0xF;

// a map of `scene` fused from the stand at the origin (odom = world: no drift yet); the
// window is 3 x 3 m around the base, the camera sees the ground from about x = 0.8 m
struct FusedMap {
  explicit FusedMap(const std::string& mjcf) : scene(mjcf) {
    map.Configure(ElevationMapConfig{});
    const auto base = StandingBase(0.0, 0.0);
    FuseStanding(map, scene.RenderDepth(base * testing::FrontCameraInBase(), FrontCameraIntrinsics()), base, 3, false);
  }
  RayScene scene;
  ElevationMap map;
};

// four contact points on the seen ground ahead of the camera, at the true terrain height
// plus `e_z` (the estimate's vertical error now; the map holds the terrain at e_z = 0)
std::array<Eigen::Vector3d, kDriftFeet> Feet(const RayScene& scene, double e_z) {
  std::array<Eigen::Vector3d, kDriftFeet> p;
  const double xy[kDriftFeet][2] = {{1.30, 0.15}, {1.30, -0.15}, {1.10, 0.15}, {1.10, -0.15}};
  for (int leg = 0; leg < kDriftFeet; ++leg) {
    p[leg] = {xy[leg][0], xy[leg][1], scene.HeightAt(xy[leg][0], xy[leg][1]) + e_z};
  }
  return p;
}

double MapHeight(const ElevationMap& map, double x, double y) {
  return map.Height(map.GlobalIndexX(x), map.GlobalIndexY(y));
}

TEST(MapDriftCorrection, RecoversAKnownOffsetWithin2mm) {
  FusedMap world(testing::FlatScene());
  MapDriftCorrectionConfig config;
  config.deadband_m = 0.0;  // exact (the deadband's own test is below)
  MapDriftCorrector drift;
  drift.Configure(config);
  // the estimate sank 4 cm since the map was made: the map is 4 cm high under the feet
  const double e_z = -0.04;
  const auto feet = Feet(world.scene, e_z);
  const double far_before = MapHeight(world.map, 1.45, 0.4);  // a cell no foot is near
  MapDriftUpdate u;
  for (int k = 0; k < 150; ++k) u = drift.Update(world.map, feet, kAllStance, k * kFrameS);  // 10 s
  EXPECT_EQ(u.feet_used, 4);
  EXPECT_NEAR(drift.offset_m(), e_z, 0.002);
  EXPECT_NEAR(u.mean_residual_m, 0.0, 0.002);
  // the whole map moved with it, not only the cells under the feet
  EXPECT_NEAR(MapHeight(world.map, 1.45, 0.4) - far_before, drift.offset_m(), 1e-5);
  // against the truth: the map now agrees with the feet's (drifted) frame
  for (int leg = 0; leg < kDriftFeet; ++leg) {
    EXPECT_NEAR(MapHeight(world.map, feet[leg].x(), feet[leg].y()), feet[leg].z(), 0.003) << leg;
  }
  // the first update measured the whole offset
  MapDriftCorrector fresh;
  FusedMap again(testing::FlatScene());
  fresh.Configure(config);
  const MapDriftUpdate first = fresh.Update(again.map, feet, kAllStance, 0.0);
  EXPECT_NEAR(first.mean_residual_m, -e_z, 0.002);
  EXPECT_NEAR(first.shift_m, config.gain * e_z + config.rate_gain * e_z * config.max_dt_s, 0.001);
}

// A residual within the deadband is noise: the map is not moved at all (a run without
// drift stays bit for bit as it was); beyond it the correction brings it back inside.
TEST(MapDriftCorrection, TheDeadbandLeavesNoiseAlone) {
  const MapDriftCorrectionConfig config;  // the shipped deadband, 5 mm
  for (const double e_z : {0.003, -0.004}) {
    FusedMap world(testing::FlatScene());
    MapDriftCorrector drift;
    drift.Configure(config);
    const double before = MapHeight(world.map, 1.3, 0.15);
    for (int k = 0; k < 60; ++k) drift.Update(world.map, Feet(world.scene, e_z), kAllStance, k * kFrameS);
    EXPECT_EQ(drift.offset_m(), 0.0) << e_z;
    EXPECT_EQ(drift.rate_mps(), 0.0) << e_z;
    EXPECT_EQ(MapHeight(world.map, 1.3, 0.15), before) << e_z;
  }
  FusedMap world(testing::FlatScene());
  MapDriftCorrector drift;
  drift.Configure(config);
  MapDriftUpdate u;
  for (int k = 0; k < 300; ++k) u = drift.Update(world.map, Feet(world.scene, 0.03), kAllStance, k * kFrameS);
  EXPECT_LE(std::abs(u.mean_residual_m), config.deadband_m + 0.002);
  EXPECT_NEAR(drift.offset_m(), 0.03, config.deadband_m + 0.002);
}

// A steady drift: the estimate rises at 1 cm/s while the map's cells are never measured
// again. The integral part follows it with no residual left; the proportional part alone
// lags by v dt / gain.
TEST(MapDriftCorrection, FollowsASteadyDriftWithoutResidual) {
  const double v = 0.01;  // [m/s]
  const auto run = [&](double rate_gain) {
    FusedMap world(testing::FlatScene());
    MapDriftCorrectionConfig config;
    config.rate_gain = rate_gain;
    config.deadband_m = 0.0;
    MapDriftCorrector drift;
    drift.Configure(config);
    MapDriftUpdate u;
    for (int k = 0; k < 300; ++k) {  // 20 s
      u = drift.Update(world.map, Feet(world.scene, v * k * kFrameS), kAllStance, k * kFrameS);
    }
    EXPECT_NEAR(drift.offset_m(), v * 299 * kFrameS, 0.005) << rate_gain;
    return u;
  };
  const MapDriftUpdate pi = run(0.1);
  EXPECT_LT(std::abs(pi.mean_residual_m), 5e-4);
  EXPECT_NEAR(pi.rate_mps, v, 1e-3);
  const MapDriftUpdate p = run(0.0);
  EXPECT_NEAR(p.mean_residual_m, -v * kFrameS / MapDriftCorrectionConfig{}.gain, 5e-4) << "the lag of P alone";
  EXPECT_EQ(p.rate_mps, 0.0);
}

TEST(MapDriftCorrection, DisabledMeasuresButNeverShifts) {
  FusedMap world(testing::FlatScene());
  MapDriftCorrectionConfig config;
  config.enabled = false;
  MapDriftCorrector drift;
  drift.Configure(config);
  const auto feet = Feet(world.scene, 0.03);
  const double before = MapHeight(world.map, 1.3, 0.15);
  MapDriftUpdate u;
  for (int k = 0; k < 20; ++k) u = drift.Update(world.map, feet, kAllStance, k * kFrameS);
  EXPECT_EQ(u.feet_used, 4);
  EXPECT_NEAR(u.mean_residual_m, -0.03, 0.002);
  EXPECT_EQ(u.shift_m, 0.0);
  EXPECT_EQ(drift.offset_m(), 0.0);
  EXPECT_EQ(MapHeight(world.map, 1.3, 0.15), before);
}

// A swing foot is above the terrain: it must not pull the map up to it.
TEST(MapDriftCorrection, DoesNotReactToASwingFoot) {
  FusedMap world(testing::FlatScene());
  MapDriftCorrector drift;
  drift.Configure(MapDriftCorrectionConfig{});
  auto feet = Feet(world.scene, 0.0);  // three stance feet agree with the map
  feet[0].z() += 0.06;                 // LF in swing, 6 cm up (inside the residual gate)
  const std::uint8_t lf_swing = kAllStance & ~1u;
  MapDriftUpdate u;
  for (int k = 0; k < 60; ++k) u = drift.Update(world.map, feet, lf_swing, k * kFrameS);
  EXPECT_EQ(u.foot[0], DriftFoot::kSwing);
  EXPECT_TRUE(std::isnan(u.residual_m[0]));
  EXPECT_EQ(u.feet_used, 3);
  EXPECT_NEAR(drift.offset_m(), 0.0, 0.002);
  // no stance foot at all: nothing happens
  const MapDriftUpdate none = drift.Update(world.map, feet, 0, 60 * kFrameS);
  EXPECT_EQ(none.feet_used, 0);
  EXPECT_TRUE(std::isnan(none.mean_residual_m));
  EXPECT_EQ(none.shift_m, 0.0);
  // the same foot flagged as stance would have pulled the map: the flag is what matters
  MapDriftCorrector wrong;
  wrong.Configure(MapDriftCorrectionConfig{});
  for (int k = 0; k < 60; ++k) wrong.Update(world.map, feet, kAllStance, k * kFrameS);
  EXPECT_GT(wrong.offset_m(), 0.008);  // 1.5 cm mean residual less the 5 mm deadband
}

TEST(MapDriftCorrection, TheRateIsBounded) {
  FusedMap world(testing::FlatScene());
  MapDriftCorrectionConfig config;
  config.gain = 1.0;
  config.rate_gain = 0.0;
  config.max_rate_mps = 0.01;  // 1 cm/s
  MapDriftCorrector drift;
  drift.Configure(config);
  const auto feet = Feet(world.scene, 0.05);
  for (int k = 0; k < 15; ++k) {  // 1 s of frames
    const MapDriftUpdate u = drift.Update(world.map, feet, kAllStance, k * kFrameS);
    const double allowed = config.max_rate_mps * (k == 0 ? config.max_dt_s : kFrameS);
    EXPECT_LE(std::abs(u.shift_m), allowed + 1e-12) << k;
    EXPECT_GT(u.shift_m, 0.0) << k;  // the map follows the feet up
  }
  // 1 s at 1 cm/s (plus the first update's max_dt_s)
  EXPECT_NEAR(drift.offset_m(), 0.01 * (14 * kFrameS + config.max_dt_s), 1e-6);
  EXPECT_EQ(drift.counters().rate_limited, 15u);
  // a long gap credits at most max_dt_s
  const MapDriftUpdate late = drift.Update(world.map, feet, kAllStance, 100.0);
  EXPECT_NEAR(late.shift_m, config.max_rate_mps * config.max_dt_s, 1e-12);
}

// A foot next to a riser compares with both levels: it is left out, as is a foot whose
// residual is beyond the gate or whose cell was never seen.
TEST(MapDriftCorrection, IgnoresEdgesGatedAndUnknownFeet) {
  FusedMap world(testing::StepScene(1.2, 0.15));
  MapDriftCorrector drift;
  drift.Configure(MapDriftCorrectionConfig{});
  std::array<Eigen::Vector3d, kDriftFeet> feet = {
      Eigen::Vector3d(1.21, 0.15, 0.15),   // on the step, at its edge
      Eigen::Vector3d(1.4, -0.15, 0.15),   // on the step: used
      Eigen::Vector3d(1.0, 0.15, 0.15),    // on the ground but 15 cm above it: gated
      Eigen::Vector3d(-1.0, -0.15, 0.0)};  // behind the camera: never seen
  const MapDriftUpdate u = drift.Update(world.map, feet, kAllStance, 0.0);
  EXPECT_EQ(u.foot[0], DriftFoot::kEdge);
  EXPECT_EQ(u.foot[1], DriftFoot::kUsed);
  EXPECT_EQ(u.foot[2], DriftFoot::kGated);
  EXPECT_NEAR(u.residual_m[2], -0.15, 0.005);
  EXPECT_EQ(u.foot[3], DriftFoot::kUnknownCell);
  EXPECT_EQ(u.feet_used, 1);
  EXPECT_NEAR(u.mean_residual_m, 0.0, 0.003);
  EXPECT_EQ(drift.counters().feet[static_cast<int>(DriftFoot::kEdge)], 1u);
}

TEST(MapDriftCorrection, BadConfigNamesTheField) {
  MapDriftCorrector drift;
  MapDriftCorrectionConfig bad;
  bad.gain = 0.0;
  try {
    drift.Configure(bad);
    FAIL() << "gain 0 accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("gain"), std::string::npos) << e.what();
  }
  bad = {};
  bad.min_feet = 0;
  EXPECT_THROW(drift.Configure(bad), std::invalid_argument);
  // not configured: nothing measured or shifted
  FusedMap world(testing::FlatScene());
  const MapDriftUpdate u = drift.Update(world.map, Feet(world.scene, 0.05), kAllStance, 0.0);
  EXPECT_EQ(u.feet_used, 0);
  EXPECT_EQ(u.shift_m, 0.0);
}

TEST(MapDriftCorrection, UpdateAndShiftDoNotAllocate) {
  FusedMap world(testing::FlatScene());
  MapDriftCorrector drift;
  drift.Configure(MapDriftCorrectionConfig{});
  const auto feet = Feet(world.scene, 0.02);
  if (!stride::testing::kMallocCounterAvailable) GTEST_SKIP() << "malloc is owned by the sanitizer";
  std::size_t allocations = 0;
  MapDriftUpdate u;
  {
    stride::testing::MallocCounter counter;
    for (int k = 0; k < 5; ++k) u = drift.Update(world.map, feet, kAllStance, k * kFrameS);
    world.map.ShiftHeights(0.01);
    allocations = counter.count();
  }
  EXPECT_EQ(allocations, 0u);
  EXPECT_EQ(u.feet_used, 4);
}

}  // namespace
}  // namespace stride::perception
