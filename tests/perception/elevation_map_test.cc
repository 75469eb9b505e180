#include "perception/elevation_map.h"

#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <memory>

#include "perception_test_util.h"
#include "test_support/malloc_counter.h"

namespace stride::perception {
namespace {

using testing::CompareToTruth;
using testing::FrontCameraInBase;
using testing::FrontCameraIntrinsics;
using testing::FuseStanding;
using testing::MakeInput;
using testing::RayScene;
using testing::StandingBase;

// the robot stands 1 m before a 15 cm step (base at x = 0, step face at x = 1)
struct StepWorld {
  StepWorld() : scene(testing::StepScene(1.0, 0.15)) {
    ideal = scene.RenderDepth(StandingBase(0.0, 0.0) * FrontCameraInBase(), FrontCameraIntrinsics());
  }
  RayScene scene;
  std::vector<float> ideal;
};
const StepWorld& Step() {
  static const StepWorld world;
  return world;
}

TEST(ElevationMap, IdealDepthStepRmsBelow1cm) {
  ElevationMap map;
  map.Configure(ElevationMapConfig{});
  FuseStanding(map, Step().ideal, StandingBase(0.0, 0.0), 3, false);
  const auto e = CompareToTruth(map, Step().scene);
  EXPECT_GT(e.cells, 2000);
  EXPECT_LT(e.rms, 0.01) << "max " << e.max_abs;
  std::printf("[ info ] ideal: RMS %.4f m, max %.4f m over %d cells\n", e.rms, e.max_abs, e.cells);
}

TEST(ElevationMap, StereoNoiseStepRmsBelow2p5cm) {
  ElevationMap map;
  map.Configure(ElevationMapConfig{});
  FuseStanding(map, Step().ideal, StandingBase(0.0, 0.0), 10, true);
  const auto e = CompareToTruth(map, Step().scene);
  EXPECT_GT(e.cells, 2000);
  EXPECT_LT(e.rms, 0.025) << "max " << e.max_abs;
  std::printf("[ info ] stereo_noise: RMS %.4f m, max %.4f m over %d cells\n", e.rms, e.max_abs, e.cells);
}

// the robot translates (kinematically); cells seen before keep their odom heights and
// new cells match the truth
TEST(ElevationMap, MovingKeepsWorldHeights) {
  ElevationMapConfig config;
  ElevationMap map;
  map.Configure(config);
  const RayScene& scene = Step().scene;
  FuseStanding(map, Step().ideal, StandingBase(0.0, 0.0), 1, false);
  struct Seen {
    int kx, ky;
    float h;
  };
  std::vector<Seen> seen;
  for (int kx = map.min_index_x(); kx < map.min_index_x() + map.size_x(); ++kx)
    for (int ky = map.min_index_y(); ky < map.min_index_y() + map.size_y(); ++ky)
      if (map.IsValid(kx, ky)) seen.push_back({kx, ky, map.Height(kx, ky)});
  ASSERT_GT(seen.size(), 2000u);

  // move 0.37 m forward and 0.11 m left, then look again from there
  const Eigen::Isometry3d base = StandingBase(0.37, 0.11);
  map.Move(base.translation());
  EXPECT_EQ(map.min_index_x(), map.GlobalIndexX(0.37) - map.size_x() / 2);
  int kept = 0;
  for (const Seen& s : seen) {
    if (!map.InWindow(s.kx, s.ky)) continue;
    ASSERT_TRUE(map.IsValid(s.kx, s.ky));
    EXPECT_EQ(map.Height(s.kx, s.ky), s.h);
    ++kept;
  }
  EXPECT_GT(kept, 1000);
  // cells that entered the window at the front are empty
  const int front_kx = map.min_index_x() + map.size_x() - 1;
  for (int ky = map.min_index_y(); ky < map.min_index_y() + map.size_y(); ++ky) {
    EXPECT_FALSE(map.IsValid(front_kx, ky));
  }
  const std::vector<float> depth = scene.RenderDepth(base * FrontCameraInBase(), FrontCameraIntrinsics());
  FuseStanding(map, depth, base, 1, false);
  const auto e = CompareToTruth(map, scene);
  EXPECT_LT(e.rms, 0.01);
  // and back: a move larger than the map clears it
  map.Move(Eigen::Vector3d(10.0, 0.0, 0.559));
  EXPECT_EQ(map.CountValid(), 0);
}

TEST(ElevationMap, SelfFilterDropsLegPoints) {
  // a "leg" (capsule) and a "foot" (box) in front of the camera
  const std::string legs =
      "<geom type='capsule' fromto='0.75 0.05 0.03 0.75 0.05 0.40' size='0.03'/>"
      "<geom type='box' pos='0.8 -0.25 0.05' size='0.04 0.04 0.05' euler='0 0 30'/>";
  RayScene scene(testing::FloorWith(legs));
  const auto base = StandingBase(0.0, 0.0);
  const auto depth = scene.RenderDepth(base * FrontCameraInBase(), FrontCameraIntrinsics());

  auto max_height = [](const ElevationMap& map) {
    float hi = -1.0f;
    for (int kx = map.min_index_x(); kx < map.min_index_x() + map.size_x(); ++kx)
      for (int ky = map.min_index_y(); ky < map.min_index_y() + map.size_y(); ++ky)
        if (map.IsValid(kx, ky)) hi = std::max(hi, map.Height(kx, ky));
    return hi;
  };
  ElevationMap map;
  map.Configure(ElevationMapConfig{});
  map.Move(base.translation());
  map.Fuse(MakeInput(depth, base * FrontCameraInBase(), FrontCameraIntrinsics()));
  EXPECT_GT(max_height(map), 0.3f);  // without the filter the leg is mapped

  std::vector<BodyCapsule> capsules = {{{0.75, 0.05, 0.03}, {0.75, 0.05, 0.40}, 0.03}};
  BodyBox box;
  box.T_odom_box.translation() << 0.8, -0.25, 0.05;
  box.T_odom_box.linear() = Eigen::AngleAxisd(30.0 * M_PI / 180.0, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  box.half_extents_m << 0.04, 0.04, 0.05;
  std::vector<BodyBox> boxes = {box};
  map.Reset();
  DepthFrameInput in = MakeInput(depth, base * FrontCameraInBase(), FrontCameraIntrinsics());
  in.body_capsules = capsules;
  in.body_boxes = boxes;
  const FuseStatus st = map.Fuse(in);
  EXPECT_GT(st.dropped_self, 500);
  EXPECT_LT(max_height(map), 0.005f);
  EXPECT_GT(map.CountValid(), 2000);
}

TEST(ElevationMap, VisibilityCleanupRemovesVanishedObstacle) {
  RayScene with_box(testing::FloorWith("<geom type='box' pos='1.1 0 0.15' size='0.05 0.3 0.15'/>"));
  RayScene empty(testing::FlatScene());
  const auto base = StandingBase(0.0, 0.0);
  const auto T_cam = base * FrontCameraInBase();
  const auto k = FrontCameraIntrinsics();
  const auto depth_box = with_box.RenderDepth(T_cam, k);
  const auto depth_empty = empty.RenderDepth(T_cam, k);

  auto tall_cells = [](const ElevationMap& map) {
    int n = 0;
    for (int kx = map.min_index_x(); kx < map.min_index_x() + map.size_x(); ++kx)
      for (int ky = map.min_index_y(); ky < map.min_index_y() + map.size_y(); ++ky)
        n += map.IsValid(kx, ky) && map.Height(kx, ky) > 0.1f;
    return n;
  };
  for (bool cleanup : {false, true}) {
    ElevationMapConfig config;
    config.visibility_cleanup = cleanup;
    ElevationMap map;
    map.Configure(config);
    map.Move(base.translation());
    map.Fuse(MakeInput(depth_box, T_cam, k));
    ASSERT_GT(tall_cells(map), 50);
    const FuseStatus st = map.Fuse(MakeInput(depth_empty, T_cam, k));
    if (cleanup) {
      EXPECT_GT(st.cleared_visibility, 0);
      EXPECT_EQ(tall_cells(map), 0);
    } else {
      EXPECT_GT(tall_cells(map), 10);
    }
  }
}

TEST(ElevationMap, MotionUncertaintyGrowsVarianceAndInvalidates) {
  RayScene scene(testing::FlatScene());
  const auto base = StandingBase(0.0, 0.0);
  const auto depth = scene.RenderDepth(base * FrontCameraInBase(), FrontCameraIntrinsics());
  ElevationMap map;
  map.Configure(ElevationMapConfig{});
  FuseStanding(map, depth, base, 1, false);
  const int kx_near = map.GlobalIndexX(0.9), kx_far = map.GlobalIndexX(1.4), ky = 0;
  ASSERT_TRUE(map.IsValid(kx_near, ky) && map.IsValid(kx_far, ky));
  const float v0 = map.Variance(kx_near, ky);
  MotionUncertainty m;
  m.translation_z_variance_m2 = 1e-4;
  m.translation_xy_variance_m2 = 1e-5;
  m.yaw_variance_rad2 = 1e-3;
  map.AddMotionUncertainty(m);
  EXPECT_NEAR(map.Variance(kx_near, ky), v0 + 1e-4, 1e-9);
  const double r_near = map.CellCenter(kx_near, ky).norm(), r_far = map.CellCenter(kx_far, ky).norm();
  EXPECT_NEAR(map.HorizontalVariance(kx_near, ky), 1e-5 + 1e-3 * r_near * r_near, 1e-8);
  EXPECT_NEAR(map.HorizontalVariance(kx_far, ky), 1e-5 + 1e-3 * r_far * r_far, 1e-8);
  EXPECT_NEAR(map.UpperBound(kx_near, ky) - map.LowerBound(kx_near, ky), 4.0 * std::sqrt(map.Variance(kx_near, ky)),
              1e-6);
  m.translation_z_variance_m2 = 0.02;  // beyond max_variance: everything goes
  map.AddMotionUncertainty(m);
  EXPECT_EQ(map.CountValid(), 0);
}

// the camera pose's orientation uncertainty enters the point variance: it grows with the
// distance, so far cells end up with larger variances than without it
TEST(ElevationMap, PoseUncertaintyEntersPointVariance) {
  RayScene scene(testing::FlatScene());
  const auto base = StandingBase(0.0, 0.0);
  const auto T_cam = base * FrontCameraInBase();
  const auto depth = scene.RenderDepth(T_cam, FrontCameraIntrinsics());
  ElevationMapConfig config;
  config.min_variance_m2 = 1e-12;  // keep the floor out of the comparison
  ElevationMap a, b;
  a.Configure(config);
  b.Configure(config);
  DepthFrameInput in = MakeInput(depth, T_cam, FrontCameraIntrinsics());
  a.Fuse(in);
  in.camera.covariance(4, 4) = std::pow(0.5 * M_PI / 180.0, 2);  // pitch 0.5 deg
  b.Fuse(in);
  const int ky = 0;
  const int near = a.GlobalIndexX(0.9), far = a.GlobalIndexX(1.45);
  const double ratio_near = b.Variance(near, ky) / a.Variance(near, ky);
  const double ratio_far = b.Variance(far, ky) / a.Variance(far, ky);
  EXPECT_GT(ratio_near, 1.5);
  EXPECT_GT(ratio_far, ratio_near);
}

TEST(ElevationMap, FuseMoveAndMotionDoNotAllocate) {
  ElevationMapConfig config;
  config.visibility_cleanup = true;
  ElevationMap map;
  map.Configure(config);
  const auto base = StandingBase(0.0, 0.0);
  const auto T_cam = base * FrontCameraInBase();
  std::vector<BodyCapsule> capsules = {{{0.75, 0.05, 0.03}, {0.75, 0.05, 0.40}, 0.03}};
  std::vector<BodyBox> boxes(1);
  boxes[0].half_extents_m << 0.1, 0.1, 0.1;
  DepthFrameInput in = MakeInput(Step().ideal, T_cam, FrontCameraIntrinsics());
  in.body_capsules = capsules;
  in.body_boxes = boxes;
  in.camera.covariance.diagonal().setConstant(1e-6);

  if (!stride::testing::kMallocCounterAvailable) GTEST_SKIP() << "malloc is owned by the sanitizer";
  std::size_t allocations = 0;
  FuseStatus st;
  {
    stride::testing::MallocCounter counter;
    map.Move(base.translation());
    st = map.Fuse(in);
    map.AddMotionUncertainty({1e-6, 1e-6, 1e-6});
    map.Move(Eigen::Vector3d(0.3, 0.1, 0.559));
    map.Fuse(in);
    allocations = counter.count();
  }
  EXPECT_EQ(allocations, 0u);
  EXPECT_EQ(st.code, FuseCode::kOk);
  EXPECT_GT(st.initialised, 1000);
  // the counter works: a vector allocates
  stride::testing::MallocCounter counter;
  auto probe = std::make_unique<std::vector<int>>(10);
  EXPECT_GT(counter.count(), 0u);
}

TEST(ElevationMap, RejectsBadInputAndConfig) {
  ElevationMap map;
  std::vector<float> depth(10, 1.0f);
  DepthFrameInput in = MakeInput(depth, Eigen::Isometry3d::Identity(), FrontCameraIntrinsics());
  EXPECT_EQ(map.Fuse(in).code, FuseCode::kNotConfigured);
  map.Configure(ElevationMapConfig{});
  in.depth.width = 5;  // does not match the intrinsics
  EXPECT_EQ(map.Fuse(in).code, FuseCode::kBadInput);
  ElevationMapConfig bad;
  bad.resolution_m = -1.0;
  EXPECT_THROW(map.Configure(bad), std::invalid_argument);
}

}  // namespace
}  // namespace stride::perception
