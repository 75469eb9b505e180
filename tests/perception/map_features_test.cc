// The feature layers of MapProcessor (map_features.cc: PCA normals, slope, curvature,
// roughness, step, uncertainty, score, binary) against a straightforward reference
// written from the contract in map_processing.h: per cell the brute-force patch of
// known cells within normal_radius_m, its covariance in double, the smallest eigenpair
// from Eigen's SelfAdjointEigenSolver, eq 2.1 / eq 2.2 term by term. The map is random:
// boxes of random size and height on a floor, seen from 3.2 m straight above through
// the stereo_noise model (centimetres of height noise: nearly every patch is far from
// a plane), with blanked image blocks so that hole filling runs too.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <cmath>
#include <random>
#include <string>

#include "perception/map_processing.h"
#include "perception_test_util.h"

namespace stride::perception {
namespace {

using testing::FrontCameraIntrinsics;
using testing::MakeInput;
using testing::RayScene;

// optical frame 3.2 m above (x0, 0) looking straight down
Eigen::Isometry3d TopCamera(double x0) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear().col(0) << 0.0, -1.0, 0.0;
  T.linear().col(1) << -1.0, 0.0, 0.0;
  T.linear().col(2) << 0.0, 0.0, -1.0;
  T.translation() << x0, 0.0, 3.2;
  return T;
}

std::string RandomBoxes(std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> pos(-1.3, 1.3), half(0.05, 0.4), height(0.02, 0.3), yaw(0.0, 90.0);
  std::string geoms;
  for (int b = 0; b < 8; ++b) {
    const double h = height(rng);
    geoms += "<geom type='box' size='" + std::to_string(half(rng)) + " " + std::to_string(half(rng)) + " " +
             std::to_string(0.5 * h) + "' pos='" + std::to_string(pos(rng)) + " " + std::to_string(pos(rng)) + " " +
             std::to_string(0.5 * h) + "' euler='0 0 " + std::to_string(yaw(rng)) + "'/>";
  }
  return testing::FloorWith(geoms);
}

struct ReferenceCell {
  bool ok = false;
  Eigen::Vector3d normal = Eigen::Vector3d::Zero();
  double eigen_gap = 0.0;  // (lambda_1 - lambda_0) / trace
  double slope = 0, curvature = 0, roughness = 0, step = 0, uncertainty = 0, score = 0;
};

// the contract of map_processing.h, cell by cell
ReferenceCell Reference(const ElevationMap& map, const MapProcessor& proc, int i, int j) {
  const SubmapLayers& L = proc.layers();
  const MapProcessingConfig& c = proc.config();
  ReferenceCell r;
  if (!L.known.at<std::uint8_t>(i, j)) return r;
  const double res = L.resolution;
  const int reach = static_cast<int>(std::ceil(c.normal_radius_m / res));
  const double r2 = c.normal_radius_m * c.normal_radius_m + 1e-12;
  std::vector<Eigen::Vector3d> points;
  for (int a = i - reach; a <= i + reach; ++a)
    for (int b = j - reach; b <= j + reach; ++b) {
      if (a < 0 || b < 0 || a >= L.size_x || b >= L.size_y || !L.known.at<std::uint8_t>(a, b)) continue;
      const double dx = (a - i) * res, dy = (b - j) * res;
      if (dx * dx + dy * dy > r2) continue;
      points.emplace_back(dx, dy, L.elevation.at<float>(a, b));
    }
  if (static_cast<int>(points.size()) < c.min_patch_cells) return r;
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const auto& p : points) mean += p;
  mean /= points.size();
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (const auto& p : points) cov += (p - mean) * (p - mean).transpose();
  cov /= points.size();
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(cov);
  const Eigen::Vector3d lambda = eig.eigenvalues().cwiseMax(0.0);
  r.ok = true;
  r.normal = eig.eigenvectors().col(0);
  if (r.normal.z() < 0.0) r.normal = -r.normal;
  r.eigen_gap = (lambda(1) - lambda(0)) / lambda.sum();
  r.slope = std::acos(std::clamp(r.normal.z(), -1.0, 1.0));
  r.curvature = lambda(0) / lambda.sum();
  double lo = 1e9, hi = -1e9;
  for (const auto& p : points) {
    r.roughness = std::max(r.roughness, std::abs((p - mean).dot(r.normal)));
    lo = std::min(lo, p.z());
    hi = std::max(hi, p.z());
  }
  r.step = hi - lo;
  const double k = map.config().bound_sigma;
  if (L.observed.at<std::uint8_t>(i, j)) {
    const int kx = L.min_index_x + i, ky = L.min_index_y + j;
    const double grad2 = (1.0 - r.normal.z() * r.normal.z()) / std::max(r.normal.z() * r.normal.z(), 1e-6);
    r.uncertainty = 2.0 * k * std::sqrt(map.Variance(kx, ky) + grad2 * map.HorizontalVariance(kx, ky));
  } else {
    // spread of the observed heights in the square window of the fill reach
    const int R = static_cast<int>(std::ceil((c.max_fill_distance_m + c.inpaint_radius_m) / res));
    double olo = 1e9, ohi = -1e9;
    for (int a = std::max(0, i - R); a <= std::min(L.size_x - 1, i + R); ++a)
      for (int b = std::max(0, j - R); b <= std::min(L.size_y - 1, j + R); ++b)
        if (L.observed.at<std::uint8_t>(a, b)) {
          olo = std::min<double>(olo, L.elevation.at<float>(a, b));
          ohi = std::max<double>(ohi, L.elevation.at<float>(a, b));
        }
    r.uncertainty = c.filled_uncertainty_m + (ohi >= olo ? ohi - olo : 0.0);
  }
  const double penalty =
      c.slope_weight / c.slope_critical_rad * r.slope + c.curvature_weight / c.curvature_critical * r.curvature +
      c.roughness_weight / c.roughness_critical_m * r.roughness + c.step_weight / c.step_critical_m * r.step +
      c.uncertainty_weight / c.uncertainty_critical_m * r.uncertainty;
  r.score = std::max(1.0 - penalty, 0.0);
  return r;
}

// seed, stereo_noise disparity sigma [px] (the default 0.08 at 3.2 m: no cell scores above 0)
class MapFeatures : public ::testing::TestWithParam<std::tuple<std::uint32_t, double>> {};

TEST_P(MapFeatures, EqualAStraightforwardReferenceOnARandomMap) {
  const auto [seed, sigma_disparity_px] = GetParam();
  RayScene scene(RandomBoxes(seed));
  const hal::PinholeIntrinsics k = FrontCameraIntrinsics();
  const Eigen::Isometry3d T = TopCamera(0.0);
  const std::vector<float> ideal = scene.RenderDepth(T, k);
  std::vector<float> depth(ideal.size());
  depth::StereoNoiseConfig noise;
  noise.seed = seed;
  noise.sigma_disparity_px = sigma_disparity_px;
  depth::ApplyStereoNoise(noise, k, {ideal.data(), k.width, k.height, k.width},
                          {depth.data(), k.width, k.height, k.width}, 0);
  // blank blocks: holes of a few cells (filled) up to some decimetres (partly unknown)
  std::mt19937 rng(seed + 100);
  std::uniform_int_distribution<int> u(0, k.width - 40), v(0, k.height - 40), size(2, 40);
  for (int b = 0; b < 12; ++b) {
    const int u0 = u(rng), v0 = v(rng), su = size(rng), sv = size(rng);
    for (int y = v0; y < v0 + sv; ++y)
      for (int x = u0; x < u0 + su; ++x) depth[y * k.width + x] = 0.0f;
  }
  ElevationMap map;
  map.Configure(ElevationMapConfig{});
  map.Move(Eigen::Vector3d::Zero());
  map.Fuse(MakeInput(depth, T, k));
  MapProcessor proc;
  proc.Configure(MapProcessingConfig{}, ElevationMapConfig{});
  const ProcessStatus st = proc.Process(map, Eigen::Vector2d::Zero());
  const SubmapLayers& L = proc.layers();
  const MapProcessingConfig& c = proc.config();
  EXPECT_GT(st.observed, 15000);
  EXPECT_GT(st.filled, 200);

  int compared = 0, conditioned = 0, unknown = 0, scored = 0;
  double worst_normal = 0.0, worst_curvature = 0.0, worst_score = 0.0;
  for (int i = 0; i < L.size_x; ++i)
    for (int j = 0; j < L.size_y; ++j) {
      const ReferenceCell r = Reference(map, proc, i, j);
      const float nz = L.normal_z.at<float>(i, j);
      if (!r.ok) {
        ++unknown;
        ASSERT_TRUE(std::isnan(nz)) << i << " " << j;
        ASSERT_TRUE(std::isnan(L.slope.at<float>(i, j)));
        ASSERT_TRUE(std::isnan(L.uncertainty.at<float>(i, j)));
        ASSERT_EQ(L.score.at<float>(i, j), 0.0f);
        ASSERT_EQ(L.binary.at<std::uint8_t>(i, j), 0);
        continue;
      }
      ++compared;
      ASSERT_NEAR(L.step.at<float>(i, j), r.step, 1e-6) << i << " " << j;
      ASSERT_NEAR(L.curvature.at<float>(i, j), r.curvature, 1e-4) << i << " " << j << " gap " << r.eigen_gap;
      worst_curvature = std::max(worst_curvature, std::abs(L.curvature.at<float>(i, j) - r.curvature));
      const Eigen::Vector3d n(L.normal_x.at<float>(i, j), L.normal_y.at<float>(i, j), nz);
      ASSERT_NEAR(n.norm(), 1.0, 1e-5);
      ASSERT_GT(nz, 0.0f);
      // the normal is only defined as far as the two smallest eigenvalues differ
      if (r.eigen_gap < 1e-3) continue;
      ++conditioned;
      const double angle = std::atan2(n.cross(r.normal).norm(), n.dot(r.normal));
      const double angle_tolerance = 2e-6 / r.eigen_gap + 1e-5;
      ASSERT_LT(angle, angle_tolerance) << i << " " << j << " gap " << r.eigen_gap;
      worst_normal = std::max(worst_normal, angle * r.eigen_gap);
      ASSERT_NEAR(L.slope.at<float>(i, j), r.slope, angle_tolerance + 1e-6);
      ASSERT_NEAR(L.roughness.at<float>(i, j), r.roughness, 1e-5 + 0.1 * angle_tolerance);
      ASSERT_NEAR(L.uncertainty.at<float>(i, j), r.uncertainty,
                  1e-5 * (1.0 + r.uncertainty) + angle_tolerance * r.uncertainty);
      const double score_tolerance = 1e-4 + 5.0 * angle_tolerance;
      const float score = L.score.at<float>(i, j);
      ASSERT_NEAR(score, r.score, score_tolerance) << i << " " << j;
      worst_score = std::max(worst_score, std::abs(score - r.score));
      scored += r.score > 0.0 && r.score < 1.0;
      if (std::abs(r.score - c.binary_threshold) > score_tolerance) {
        ASSERT_EQ(L.binary.at<std::uint8_t>(i, j), r.score >= c.binary_threshold ? 1 : 0);
      }
    }
  std::printf(
      "[ info ] seed %u: %d cells compared (%d with a defined normal), %d unknown; worst "
      "curvature %.2e, normal x gap %.2e, score %.2e; %d cells scored in (0, 1)\n",
      seed, compared, conditioned, unknown, worst_curvature, worst_normal, worst_score, scored);
  if (sigma_disparity_px < 0.05) {
    EXPECT_GT(scored, 1000);
  }
  EXPECT_GT(conditioned, 0.9 * compared);
  EXPECT_GT(unknown, 20);
}

// the submap extraction against the map's accessors, with the submap partly outside the
// map's window (and the window's storage wrapping around)
TEST(MapExtraction, CopiesTheMapsCellsAndMarksTheRestUnknown) {
  RayScene scene(RandomBoxes(7));
  const hal::PinholeIntrinsics k = FrontCameraIntrinsics();
  const std::vector<float> depth = scene.RenderDepth(TopCamera(0.3), k);
  ElevationMap map;
  map.Configure(ElevationMapConfig{});
  map.Move(Eigen::Vector3d(0.3, 0.0, 0.0));
  map.Fuse(MakeInput(depth, TopCamera(0.3), k));
  MapProcessor proc;
  proc.Configure(MapProcessingConfig{}, ElevationMapConfig{});
  for (const Eigen::Vector2d& centre :
       {Eigen::Vector2d(0.3, 0.0), Eigen::Vector2d(1.1, -0.7), Eigen::Vector2d(-0.9, 1.3)}) {
    const ProcessStatus st = proc.Process(map, centre);
    const SubmapLayers& L = proc.layers();
    int observed = 0, outside = 0;
    for (int i = 0; i < L.size_x; ++i)
      for (int j = 0; j < L.size_y; ++j) {
        const int kx = L.min_index_x + i, ky = L.min_index_y + j;
        const bool in = map.InWindow(kx, ky);
        const bool valid = in && map.IsValid(kx, ky);
        outside += !in;
        ASSERT_EQ(L.observed.at<std::uint8_t>(i, j), valid ? 1 : 0) << i << " " << j;
        if (!valid) continue;
        ++observed;
        ASSERT_EQ(L.elevation.at<float>(i, j), map.Height(kx, ky));
        ASSERT_EQ(L.variance.at<float>(i, j), map.Variance(kx, ky));
      }
    EXPECT_EQ(observed, st.observed);
    EXPECT_GT(observed, 5000);
    if (centre.x() != 0.3) {
      EXPECT_GT(outside, 5000);
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Maps, MapFeatures,
                         ::testing::Values(std::make_tuple(1u, 0.02), std::make_tuple(2u, 0.02),
                                           std::make_tuple(3u, 0.08), std::make_tuple(4u, 0.08)));

}  // namespace
}  // namespace stride::perception
