// The perception pipeline on the state estimate: a frame is fused at the estimate of its
// exposure stamp (looked up in the estimate history), the camera's attitude covariance
// enters the point variances, and the estimate's position and yaw variance growth between
// frames grows the cells' variances (ElevationMap::AddMotionUncertainty). The oracle is
// the scene's geometry (flat ground z = 0 seen through a ray-plane intersection) and
// finite differences of the camera geometry.
#include "app/perception_pipeline.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <memory>
#include <vector>

#include "estimation/estimate_history.h"
#include "perception/perception_config.h"
#include "test_support/ground_camera.h"
#include "test_support/malloc_counter.h"
#include "test_support/test_paths.h"

namespace stride::app {
namespace {

namespace ground_camera = ::stride::testing::ground_camera;

using estimation::BaseCovariance;
using estimation::EstimateHistory;
using estimation::HistoryLookup;
using estimation::TimedEstimate;

constexpr std::int64_t kTickNs = 2'500'000;  // 400 Hz

// a base trotting forward at 0.4 m/s while heaving 4 cm and pitching 0.08 rad
model::BaseState MovingBase(double t) {
  model::BaseState b;
  b.p_world_base = {0.4 * t, 0.0, 0.5 + 0.04 * std::sin(2 * M_PI * 1.5 * t)};
  const Eigen::Quaterniond q(Eigen::AngleAxisd(0.08 * std::sin(2 * M_PI * t), Eigen::Vector3d::UnitY()));
  b.quat_world_base = {q.w(), q.x(), q.y(), q.z()};
  b.v_world_base = {0.4, 0.0, 0.04 * 2 * M_PI * 1.5 * std::cos(2 * M_PI * 1.5 * t)};
  return b;
}

Eigen::Quaterniond Orientation(const model::BaseState& b) {
  return {b.quat_world_base[0], b.quat_world_base[1], b.quat_world_base[2], b.quat_world_base[3]};
}

class PerceptionPipelineTest : public ::testing::Test {
 protected:
  PerceptionPipelineTest()
      : model_(stride::testing::SourcePath("models/anymal/anymal.xml")),
        config_(perception::LoadPerceptionConfigFile(stride::testing::SourcePath("config/perception/perception.yaml"))),
        header_(ground_camera::FrontCameraHeader()),
        depth_(static_cast<std::size_t>(header_.width) * header_.height, 0.0f),
        q_(model_.KeyframeJoints("stand")) {}

  TimedEstimate Estimate(const model::BaseState& base, std::int64_t stamp_ns) const {
    TimedEstimate e;
    e.stamp_ns = stamp_ns;
    e.base = base;
    e.q = q_;
    return e;
  }
  // mean and max |height| of the valid cells (flat ground: 0) and their count
  struct HeightError {
    double mean = 0.0, max = 0.0;
    int cells = 0;
  };
  static HeightError GroundError(const perception::ElevationMap& map) {
    HeightError e;
    for (int kx = map.min_index_x(); kx < map.min_index_x() + map.size_x(); ++kx) {
      for (int ky = map.min_index_y(); ky < map.min_index_y() + map.size_y(); ++ky) {
        if (!map.IsValid(kx, ky)) continue;
        const double h = std::abs(map.Height(kx, ky));
        e.mean += h;
        e.max = std::max(e.max, h);
        ++e.cells;
      }
    }
    if (e.cells > 0) e.mean /= e.cells;
    return e;
  }

  model::RobotModel model_;
  perception::PerceptionConfig config_;
  hal::DepthFrameHeader header_;
  std::vector<float> depth_;
  model::Vector12 q_;
};

// The estimate history of a moving base, a frame exposed between two ticks 0.1 s before
// the newest estimate: fused at the estimate of its stamp, the ground comes out flat; at
// the newest estimate (the pose 0.1 s later: 4 cm further, heave and pitch changed) it
// does not.
TEST_F(PerceptionPipelineTest, AFrameIsFusedAtTheEstimateOfItsExposureStamp) {
  EstimateHistory history;
  for (std::int64_t k = 0; k < 100; ++k) history.Push(k * kTickNs, MovingBase(k * 2.5e-3), q_, nullptr);
  const std::int64_t exposure_ns = 59 * kTickNs + 1'000'000;  // between ticks 59 and 60
  header_.stamp_ns = exposure_ns;
  const model::BaseState truth = MovingBase(exposure_ns * 1e-9);
  ground_camera::RenderGroundDepth(header_, truth.p_world_base, Orientation(truth), 0.0, depth_.data());

  TimedEstimate at_stamp;
  ASSERT_EQ(history.At(exposure_ns, at_stamp), HistoryLookup::kInterpolated);
  PerceptionPipeline matched(config_, 1, 0.7, model_);
  matched.OnDepthFrame(header_, depth_.data(), at_stamp);
  ASSERT_EQ(matched.stats().frames_fused, 1u);
  const HeightError good = GroundError(matched.map());
  EXPECT_GT(good.cells, 2000);
  EXPECT_LT(good.max, 2e-3) << "the pose of the stamp, interpolated between two ticks";

  TimedEstimate newest;
  ASSERT_EQ(history.At(99 * kTickNs, newest), HistoryLookup::kInterpolated);
  PerceptionPipeline latest(config_, 1, 0.7, model_);
  latest.OnDepthFrame(header_, depth_.data(), newest);
  const HeightError bad = GroundError(latest.map());
  EXPECT_GT(bad.cells, 2000);
  EXPECT_GT(bad.mean, 0.01) << "the latest estimate puts the ground centimetres off";
  std::printf("ground height error: at the stamp mean %.5f max %.5f m; at the latest estimate mean %.4f max %.4f m\n",
              good.mean, good.max, bad.mean, bad.max);
}

// The camera covariance is the height variance a rotation of the base about its origin
// gives a ground point: J Sigma_theta J^T with J = d h / d theta by finite differences of
// the geometry (base rotated by R Exp(theta), camera on its lever arm), against the map's
// own pose term e_z^T S_tt e_z + 2 e_z^T S_tr j + j^T S_rr j, j = (d_y, -d_x, 0).
TEST_F(PerceptionPipelineTest, CameraCovarianceIsTheHeightVarianceOfTheBaseAttitude) {
  const model::BaseState base = MovingBase(0.3);
  const Eigen::Matrix3d R = Orientation(base).toRotationMatrix();
  const Eigen::Vector3d p_base_camera(header_.p_base_camera[0], header_.p_base_camera[1], header_.p_base_camera[2]);
  Eigen::Matrix3d A;
  A << 3, 1, 0.5, 1, 2, -0.3, 0.5, -0.3, 4;
  const Eigen::Matrix3d sigma_theta = 1e-4 * A * A.transpose();  // full, correlated
  const Eigen::Matrix<double, 6, 6> S = CameraPoseCovariance(R, p_base_camera, sigma_theta);
  // a point seen by the camera (camera frame offset), in the base frame
  const Eigen::Vector3d p_camera_point_base(0.9, -0.3, -0.45);
  const auto height = [&](const Eigen::Vector3d& theta) {
    const Eigen::Matrix3d Rt =
        R * Eigen::AngleAxisd(theta.norm(), theta.norm() > 0 ? theta.normalized() : Eigen::Vector3d::UnitX())
                .toRotationMatrix();
    return (base.p_world_base + Rt * (p_base_camera + p_camera_point_base)).z();
  };
  Eigen::RowVector3d g;
  constexpr double kEps = 1e-6;
  for (int i = 0; i < 3; ++i) {
    const Eigen::Vector3d e = kEps * Eigen::Vector3d::Unit(i);
    g[i] = (height(e) - height(-e)) / (2 * kEps);
  }
  const double expected = g * sigma_theta * g.transpose();
  const Eigen::Vector3d d = R * p_camera_point_base;  // camera -> point, odom
  const Eigen::Vector3d j(d.y(), -d.x(), 0.0);
  const double map_term = S(2, 2) + 2.0 * S.block<1, 3>(2, 3).dot(j) + j.dot(S.block<3, 3>(3, 3) * j);
  EXPECT_NEAR(map_term, expected, 1e-9 * expected);
  EXPECT_GT(expected, 1e-5);
  EXPECT_TRUE(S.isApprox(S.transpose()));
}

// Standing still with growing position and yaw variance: every cell the first frame put
// into the map grows by exactly the estimate's growth between frames (the later frames
// see nothing), the horizontal variance by the xy growth plus the yaw growth times the
// squared distance to the robot; a cell past max_variance_m2 is dropped; a shrinking
// covariance or an estimate without one adds nothing.
TEST_F(PerceptionPipelineTest, CellVariancesGrowWithTheEstimatesUncertaintyBetweenFrames) {
  const model::BaseState base = MovingBase(0.0);
  TimedEstimate e = Estimate(base, 0);
  e.has_covariance = true;
  e.covariance.p_world_base = 1e-6 * Eigen::Matrix3d::Identity();
  e.covariance.theta_base = 1e-8 * Eigen::Matrix3d::Identity();
  PerceptionPipeline pipeline(config_, 1, 0.7, model_);
  ground_camera::RenderGroundDepth(header_, base.p_world_base, Orientation(base), 0.0, depth_.data());
  pipeline.OnDepthFrame(header_, depth_.data(), e);
  const perception::ElevationMap& map = pipeline.map();
  const int kx = map.GlobalIndexX(1.0), ky = map.GlobalIndexY(0.1);
  ASSERT_TRUE(map.IsValid(kx, ky));
  const double v0 = map.Variance(kx, ky), h0 = map.HorizontalVariance(kx, ky);
  const Eigen::Vector2d d = map.CellCenter(kx, ky) - map.p_odom_base().head<2>();
  EXPECT_EQ(pipeline.stats().motion_updates, 0u) << "nothing before the first frame";

  std::fill(depth_.begin(), depth_.end(), 0.0f);  // the camera sees nothing from now on
  double grown_z = 0.0, grown_h = 0.0;
  const double max_variance = config_.elevation_map.max_variance_m2;
  int frame = 1;
  for (; frame < 200 && map.IsValid(kx, ky); ++frame) {
    e.stamp_ns = frame * 50'000'000;
    header_.stamp_ns = e.stamp_ns;
    e.covariance.p_world_base.diagonal() += Eigen::Vector3d(2e-5, 4e-5, 1e-4);
    e.covariance.theta_base(2, 2) += 1e-6;  // level base: yaw is theta_z
    pipeline.OnDepthFrame(header_, depth_.data(), e);
    grown_z += 1e-4;
    grown_h += 3e-5 + 1e-6 * d.squaredNorm();
    if (v0 + grown_z > max_variance) break;
    ASSERT_TRUE(map.IsValid(kx, ky)) << "frame " << frame;
    EXPECT_NEAR(map.Variance(kx, ky), v0 + grown_z, 1e-6 * (v0 + grown_z)) << "frame " << frame;
    EXPECT_NEAR(map.HorizontalVariance(kx, ky), h0 + grown_h, 1e-5 * (h0 + grown_h)) << "frame " << frame;
  }
  EXPECT_FALSE(map.IsValid(kx, ky)) << "dropped past max_variance_m2";
  EXPECT_EQ(frame, static_cast<int>(std::floor((max_variance - v0) / 1e-4)) + 1);
  EXPECT_EQ(pipeline.stats().motion_updates, static_cast<std::uint64_t>(frame));
  EXPECT_NEAR(pipeline.stats().motion_variance_z_m2, grown_z, 1e-12);

  // a fresh map: a reset covariance (shrunk) and an estimate without covariance add nothing
  PerceptionPipeline second(config_, 1, 0.7, model_);
  ground_camera::RenderGroundDepth(header_, base.p_world_base, Orientation(base), 0.0, depth_.data());
  second.OnDepthFrame(header_, depth_.data(), e);
  const double v1 = second.map().Variance(kx, ky);
  std::fill(depth_.begin(), depth_.end(), 0.0f);
  e.covariance.p_world_base = 1e-6 * Eigen::Matrix3d::Identity();
  second.OnDepthFrame(header_, depth_.data(), e);
  e.has_covariance = false;
  second.OnDepthFrame(header_, depth_.data(), e);
  EXPECT_EQ(second.map().Variance(kx, ky), v1);
  EXPECT_EQ(second.stats().motion_variance_z_m2, 0.0);
}

// The thesis's map drift on a synthetic walk: the base moves 1.5 m forward over flat
// ground while the estimate's height drifts up by 2 cm per metre (the truth renders the
// depth, the estimate fuses it). The cells the feet then stand on were measured when the
// drift was smaller, so without the correction the map lies centimetres below the
// estimated feet; with it (the shipped config) their mean agrees within the deadband
// (5 mm) and a millimetre. The stand
// keyframe's feet are in stance throughout.
TEST_F(PerceptionPipelineTest, TheDriftCorrectionKeepsTheMapAtTheStanceFeet) {
  const double drift_per_m = 0.02;
  const auto run = [&](bool correct) {
    perception::PerceptionConfig config = config_;
    config.map_drift_correction.enabled = correct;
    auto pipeline = std::make_unique<PerceptionPipeline>(config, 1000, 0.7, model_);
    model::BaseState truth;
    truth.p_world_base.z() = model_.KeyframeBaseHeight("stand");
    for (int frame = 0; frame < 90; ++frame) {  // 3 s walking at 0.5 m/s, then 3 s standing
      truth.p_world_base.x() = std::min(frame, 45) * 0.5 / 15.0;
      TimedEstimate e = Estimate(truth, frame * 66'666'667LL);
      e.base.p_world_base.z() += drift_per_m * truth.p_world_base.x();
      e.stance_mask = 0xF;
      header_.stamp_ns = e.stamp_ns;
      ground_camera::RenderGroundDepth(header_, truth.p_world_base, Orientation(truth), 0.0, depth_.data());
      pipeline->OnDepthFrame(header_, depth_.data(), e);
    }
    return pipeline;
  };
  const auto on = run(true);
  const auto off = run(false);
  // the feet's estimated contact heights: the truth (the ground, z = 0) plus the drift
  const double e_z = drift_per_m * 1.5;
  const auto under_feet = [&](const PerceptionPipeline& p) {
    const DriftLogRecord& last = p.drift_log().back();
    double worst = 0.0;
    int used = 0;
    for (int leg = 0; leg < 4; ++leg) {
      if (last.foot[leg] != perception::DriftFoot::kUsed) continue;
      worst = std::max(worst, std::abs(last.residual_m[leg]));
      ++used;
    }
    EXPECT_GE(used, 2) << "feet on cells the camera saw";
    return worst;
  };
  ASSERT_EQ(on->drift_log().size(), 90u);
  EXPECT_GT(under_feet(*off), 0.01) << "uncorrected: the map lies below the drifted feet";
  // the mean over the feet within the deadband; the hind feet stand on older cells than the
  // front ones (one shift cannot fit both), so the worst foot is only halved
  EXPECT_LT(std::abs(on->drift_log().back().mean_residual_m), config_.map_drift_correction.deadband_m + 0.001);
  EXPECT_LT(under_feet(*on), 0.5 * under_feet(*off));
  EXPECT_EQ(off->drift().offset_m(), 0.0);
  EXPECT_GT(on->drift().offset_m(), 0.005) << "the map followed the estimate up";
  EXPECT_LT(on->drift().offset_m(), e_z + 0.005);
  std::printf("map under the feet after 1.5 m at %.0f cm/m: corrected %.4f m, uncorrected %.4f m; offset %.4f m\n",
              100 * drift_per_m, under_feet(*on), under_feet(*off), on->drift().offset_m());
}

// A depth frame through the pipeline (self-filter, motion uncertainty, drift correction,
// fusion; no processing) allocates nothing.
TEST_F(PerceptionPipelineTest, AFrameWithTheDriftCorrectionDoesNotAllocate) {
  PerceptionPipeline pipeline(config_, 1000, 0.7, model_);
  model::BaseState base;
  base.p_world_base.z() = model_.KeyframeBaseHeight("stand");
  TimedEstimate e = Estimate(base, 0);
  e.stance_mask = 0xF;
  e.has_covariance = true;
  e.covariance.p_world_base = 1e-6 * Eigen::Matrix3d::Identity();
  ground_camera::RenderGroundDepth(header_, base.p_world_base, Orientation(base), 0.0, depth_.data());
  pipeline.OnDepthFrame(header_, depth_.data(), e);
  if (!stride::testing::kMallocCounterAvailable) GTEST_SKIP() << "malloc is owned by the sanitizer";
  std::size_t allocations = 0;
  {
    stride::testing::MallocCounter counter;
    for (int frame = 1; frame < 4; ++frame) {
      e.stamp_ns = frame * 66'666'667LL;
      header_.stamp_ns = e.stamp_ns;
      e.base.p_world_base.z() += 0.002;
      e.covariance.p_world_base.diagonal().array() += 1e-6;
      pipeline.OnDepthFrame(header_, depth_.data(), e);
    }
    allocations = counter.count();
  }
  EXPECT_EQ(allocations, 0u);
  EXPECT_EQ(pipeline.stats().frames_fused, 4u);
  EXPECT_EQ(pipeline.drift_log().size(), 4u);
}

// The yaw growth is the rotation variance about the odom z axis: with the base rolled by
// 90 deg, yaw is the base's y axis.
TEST(MotionUncertaintyBetween, YawIsTheRotationAboutTheOdomVertical) {
  BaseCovariance before, after;
  after.theta_base(1, 1) = 4e-4;  // about the base y axis
  after.theta_base(2, 2) = 9e-4;  // about the base z axis
  const Eigen::Matrix3d rolled = Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitX()).toRotationMatrix();
  EXPECT_NEAR(MotionUncertaintyBetween(before, rolled, after, rolled).yaw_variance_rad2, 4e-4, 1e-15);
  EXPECT_NEAR(MotionUncertaintyBetween(before, Eigen::Matrix3d::Identity(), after, Eigen::Matrix3d::Identity())
                  .yaw_variance_rad2,
              9e-4, 1e-15);
  after.p_world_base.diagonal() << 1e-4, 3e-4, 5e-4;
  const perception::MotionUncertainty m =
      MotionUncertaintyBetween(before, Eigen::Matrix3d::Identity(), after, Eigen::Matrix3d::Identity());
  EXPECT_DOUBLE_EQ(m.translation_xy_variance_m2, 2e-4);
  EXPECT_DOUBLE_EQ(m.translation_z_variance_m2, 5e-4);
  // shrinking: nothing
  const perception::MotionUncertainty none =
      MotionUncertaintyBetween(after, Eigen::Matrix3d::Identity(), before, Eigen::Matrix3d::Identity());
  EXPECT_EQ(none.translation_xy_variance_m2, 0.0);
  EXPECT_EQ(none.translation_z_variance_m2, 0.0);
  EXPECT_EQ(none.yaw_variance_rad2, 0.0);
}

}  // namespace
}  // namespace stride::app
