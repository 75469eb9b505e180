#include "perception/map_processing.h"

#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>
#include <opencv2/photo.hpp>

#include "perception_test_util.h"

namespace stride::perception {
namespace {

using testing::FrontCameraInBase;
using testing::FrontCameraIntrinsics;
using testing::FuseStanding;
using testing::RayScene;
using testing::StandingBase;

constexpr double kEdgeX = 1.0;

double AngleDeg(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::acos(std::clamp(a.normalized().dot(b.normalized()), -1.0, 1.0)) * 180.0 / M_PI;
}

// cell centre of layer element (i, j)
Eigen::Vector2d Centre(const SubmapLayers& L, int i, int j) {
  return {(L.min_index_x + i + 0.5) * L.resolution, (L.min_index_y + j + 0.5) * L.resolution};
}

// all cells within `radius_cells` of (i, j) are observed
bool PatchObserved(const SubmapLayers& L, int i, int j, int radius_cells) {
  for (int di = -radius_cells; di <= radius_cells; ++di)
    for (int dj = -radius_cells; dj <= radius_cells; ++dj) {
      const int a = i + di, b = j + dj;
      if (a < 0 || b < 0 || a >= L.size_x || b >= L.size_y) return false;
      if (!L.observed.at<std::uint8_t>(a, b)) return false;
    }
  return true;
}

struct Processed {
  ElevationMap map;
  MapProcessor processor;
  ProcessStatus status;
};

std::unique_ptr<Processed> FuseAndProcess(const RayScene& scene, bool noise, int frames,
                                          const MapProcessingConfig& config = {}) {
  auto p = std::make_unique<Processed>();
  p->map.Configure(ElevationMapConfig{});
  p->processor.Configure(config, ElevationMapConfig{});
  const auto base = StandingBase(0.0, 0.0);
  const auto depth = scene.RenderDepth(base * FrontCameraInBase(), FrontCameraIntrinsics());
  FuseStanding(p->map, depth, base, frames, noise);
  p->status = p->processor.Process(p->map, base.translation().head<2>());
  return p;
}

class StepScore : public ::testing::TestWithParam<bool> {
 protected:
  static void SetUpTestSuite() {
    scene_ = new RayScene(testing::StepScene(kEdgeX, 0.15));
    ideal_ = FuseAndProcess(*scene_, false, 3).release();
    noisy_ = FuseAndProcess(*scene_, true, 10).release();
  }
  static void TearDownTestSuite() {
    delete ideal_;
    delete noisy_;
    delete scene_;
  }
  const Processed& P() const { return GetParam() ? *noisy_ : *ideal_; }
  static RayScene* scene_;
  static Processed* ideal_;
  static Processed* noisy_;
};
RayScene* StepScore::scene_ = nullptr;
Processed* StepScore::ideal_ = nullptr;
Processed* StepScore::noisy_ = nullptr;

TEST_P(StepScore, EveryCellWithin3cmOfTheEdgeIsUnsafe) {
  const SubmapLayers& L = P().processor.layers();
  int checked = 0, safe = 0;
  for (int i = 0; i < L.size_x; ++i)
    for (int j = 0; j < L.size_y; ++j) {
      const Eigen::Vector2d c = Centre(L, i, j);
      if (!L.known.at<std::uint8_t>(i, j) || std::abs(c.x() - kEdgeX) > 0.03 + 1e-9) continue;
      ++checked;
      safe += L.binary.at<std::uint8_t>(i, j);
    }
  EXPECT_GT(checked, 150);
  EXPECT_EQ(safe, 0);
}

TEST_P(StepScore, ObservedFlatCellsAwayFromTheEdgeAreSafe) {
  const SubmapLayers& L = P().processor.layers();
  int checked = 0, safe = 0;
  for (int i = 0; i < L.size_x; ++i)
    for (int j = 0; j < L.size_y; ++j) {
      const Eigen::Vector2d c = Centre(L, i, j);
      if (!L.observed.at<std::uint8_t>(i, j) || std::abs(c.x() - kEdgeX) <= 0.10) continue;
      ++checked;
      safe += L.binary.at<std::uint8_t>(i, j);
    }
  EXPECT_GT(checked, 2000);
  EXPECT_GE(safe, 0.99 * checked) << safe << " of " << checked;
}

TEST_P(StepScore, UnsafeSearchFindsTheEdgeWithinOneCell) {
  const MapProcessor& proc = P().processor;
  const double res = proc.layers().resolution;
  for (double y : {-0.3, 0.0, 0.21, 0.35}) {
    const UnsafeSearchResult up = proc.FindClosestUnsafe({0.82, y}, {1.4, y});
    ASSERT_TRUE(up.found) << y;
    EXPECT_FALSE(up.start_unsafe);
    EXPECT_LE(std::abs(up.p_odom_edge.x() - kEdgeX), res + 1e-9) << y;
    EXPECT_NEAR(up.p_odom_edge.y(), y, 1e-9);
    EXPECT_NEAR(up.edge_height_change_m, 0.15, 0.03);
    EXPECT_NEAR(up.distance_to_edge_m, up.p_odom_edge.x() - 0.82, 1e-9);
    EXPECT_LE(up.distance_to_unsafe_m, up.distance_to_edge_m);
    EXPECT_LT(up.p_odom_unsafe_entry.x(), kEdgeX + 1e-9);
    const UnsafeSearchResult down = proc.FindClosestUnsafe({1.35, y}, {0.85, y});
    ASSERT_TRUE(down.found);
    EXPECT_LE(std::abs(down.p_odom_edge.x() - kEdgeX), res + 1e-9) << y;
    EXPECT_NEAR(down.edge_height_change_m, -0.15, 0.03);
  }
  // diagonal segment: the edge point lies on the segment and on the step face
  const Eigen::Vector2d a(0.85, -0.25), b(1.3, 0.2);
  const UnsafeSearchResult diag = proc.FindClosestUnsafe(a, b);
  ASSERT_TRUE(diag.found);
  EXPECT_LE(std::abs(diag.p_odom_edge.x() - kEdgeX), res + 1e-9);
  const Eigen::Vector2d ab = (b - a).normalized(), ae = diag.p_odom_edge - a;
  EXPECT_NEAR(ab.x() * ae.y() - ab.y() * ae.x(), 0.0, 1e-9);
  // on the step top and on the floor there is nothing unsafe
  EXPECT_FALSE(proc.FindClosestUnsafe({1.15, 0.0}, {1.45, 0.1}).found);
  EXPECT_FALSE(proc.FindClosestUnsafe({0.82, -0.2}, {0.88, 0.2}).found);
}

// A search that ends inside the unsafe band, short of the riser (a desired foothold just
// before a step), still puts the edge at the riser: the run is followed past the end.
TEST_P(StepScore, UnsafeSearchEndingInTheBandFindsTheRiser) {
  const MapProcessor& proc = P().processor;
  const double res = proc.layers().resolution;
  for (double y : {-0.3, 0.0, 0.21}) {
    const UnsafeSearchResult up = proc.FindClosestUnsafe({0.82, y}, {kEdgeX - 0.02, y});
    ASSERT_TRUE(up.found) << y;
    EXPECT_LT(up.p_odom_unsafe_entry.x(), kEdgeX - 0.02) << y;
    EXPECT_LE(std::abs(up.p_odom_edge.x() - kEdgeX), res + 1e-9) << y;
    EXPECT_NEAR(up.edge_height_change_m, 0.15, 0.03) << y;
    EXPECT_NEAR(up.distance_to_edge_m, up.p_odom_edge.x() - 0.82, 1e-9);
    EXPECT_FALSE(up.left_submap);
    const UnsafeSearchResult down = proc.FindClosestUnsafe({1.35, y}, {kEdgeX + 0.02, y});
    ASSERT_TRUE(down.found) << y;
    EXPECT_LE(std::abs(down.p_odom_edge.x() - kEdgeX), res + 1e-9) << y;
    EXPECT_NEAR(down.edge_height_change_m, -0.15, 0.03) << y;
  }
  // a segment ending before the band finds nothing, however close
  const double entry = proc.FindClosestUnsafe({0.82, 0.0}, {1.4, 0.0}).p_odom_unsafe_entry.x();
  EXPECT_FALSE(proc.FindClosestUnsafe({0.82, 0.0}, {entry - res, 0.0}).found);
}

TEST_P(StepScore, VarianceLayerIsTheMapsForObservedCellsAndTheUncertaintyForFilledOnes) {
  const Processed& p = P();
  const SubmapLayers& L = p.processor.layers();
  const double k = p.map.config().bound_sigma;
  const double filled_uncertainty = p.processor.config().filled_uncertainty_m;
  int observed = 0, filled = 0;
  for (int i = 0; i < L.size_x; ++i)
    for (int j = 0; j < L.size_y; ++j) {
      const float v = L.variance.at<float>(i, j);
      if (!L.known.at<std::uint8_t>(i, j)) {
        EXPECT_TRUE(std::isnan(v));
        continue;
      }
      if (L.observed.at<std::uint8_t>(i, j)) {
        ++observed;
        EXPECT_EQ(v, p.map.Variance(L.min_index_x + i, L.min_index_y + j));
        continue;
      }
      ++filled;
      // at least the variance of the filled uncertainty; where the cell has a patch
      // the bound width 2 k sigma is its uncertainty layer
      EXPECT_GE(v, std::pow(filled_uncertainty / (2.0 * k), 2) * (1 - 1e-6));
      const float u = L.uncertainty.at<float>(i, j);
      if (std::isfinite(u)) {
        EXPECT_NEAR(2.0 * k * std::sqrt(v), u, 1e-6);
      }
    }
  EXPECT_GT(observed, 2000);
  EXPECT_GT(filled, 0);
}

TEST_P(StepScore, FreeUnsafeSearchIsTheProcessorsAndRefusesBadInput) {
  const MapProcessor& proc = P().processor;
  const Eigen::Vector2d a(0.82, 0.1), b(1.4, 0.0);
  const UnsafeSearchResult member = proc.FindClosestUnsafe(a, b);
  const UnsafeSearchResult free = FindClosestUnsafe(proc.layers(), proc.config(), a, b);
  ASSERT_TRUE(member.found);
  EXPECT_EQ(free.p_odom_edge, member.p_odom_edge);
  EXPECT_EQ(free.edge_height_change_m, member.edge_height_change_m);
  EXPECT_EQ(free.distance_to_unsafe_m, member.distance_to_unsafe_m);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(FindClosestUnsafe(proc.layers(), proc.config(), {nan, 0.0}, b).found);
  EXPECT_FALSE(FindClosestUnsafe(proc.layers(), proc.config(), a, {1e300, 0.0}).found);
  EXPECT_FALSE(FindClosestUnsafe(SubmapLayers{}, proc.config(), a, b).found);
}

INSTANTIATE_TEST_SUITE_P(Depth, StepScore, ::testing::Values(false, true),
                         [](const auto& info) { return info.param ? "stereo_noise" : "ideal"; });

// normals on a flat and a 15 deg plane, both depth models
class PlaneNormals : public ::testing::TestWithParam<std::tuple<double, bool>> {};

TEST_P(PlaneNormals, WithinThreeDegrees) {
  const auto [deg, noise] = GetParam();
  RayScene scene(deg == 0.0 ? testing::FlatScene() : testing::InclineScene(deg, 0.5));
  const auto p = FuseAndProcess(scene, noise, noise ? 10 : 2);
  const SubmapLayers& L = p->processor.layers();
  const double a = deg * M_PI / 180.0;
  const Eigen::Vector3d truth(-std::sin(a), 0.0, std::cos(a));
  const int radius_cells = static_cast<int>(std::ceil(p->processor.config().normal_radius_m / L.resolution));
  int checked = 0;
  double worst = 0.0, sum = 0.0;
  for (int i = 0; i < L.size_x; ++i)
    for (int j = 0; j < L.size_y; ++j) {
      if (!PatchObserved(L, i, j, radius_cells)) continue;
      const Eigen::Vector3d n(L.normal_x.at<float>(i, j), L.normal_y.at<float>(i, j), L.normal_z.at<float>(i, j));
      const double e = AngleDeg(n, truth);
      worst = std::max(worst, e);
      sum += e;
      ++checked;
    }
  EXPECT_GT(checked, 1500);
  EXPECT_LT(worst, 3.0) << "mean " << sum / checked;
  std::printf("[ info ] %.0f deg %s: normal error mean %.2f max %.2f deg over %d cells\n", deg,
              noise ? "stereo_noise" : "ideal", sum / checked, worst, checked);
  if (deg > 0.0) {
    // the slope layer is acos(n_z)
    const int i = static_cast<int>(std::floor(1.2 / L.resolution)) - L.min_index_x;
    const int j = -L.min_index_y;
    EXPECT_NEAR(L.slope.at<float>(i, j), a, 3.0 * M_PI / 180.0);
  }
}

INSTANTIATE_TEST_SUITE_P(Planes, PlaneNormals,
                         ::testing::Combine(::testing::Values(0.0, 15.0), ::testing::Values(false, true)),
                         [](const auto& info) {
                           return std::string(std::get<0>(info.param) == 0.0 ? "flat" : "deg15") +
                                  (std::get<1>(info.param) ? "_stereo_noise" : "_ideal");
                         });

// eq 2.1 with a single measure (slope) against the true slope of the plane, and eq 2.2
TEST(FootholdScore, MatchesEquation21And22OnAnIncline) {
  RayScene scene(testing::InclineScene(15.0, 0.5));
  MapProcessingConfig c;
  c.curvature_weight = c.roughness_weight = c.step_weight = c.uncertainty_weight = 0.0;
  c.slope_weight = 1.0;
  c.slope_critical_rad = 0.5;
  for (double threshold : {0.4, 0.55}) {
    c.binary_threshold = threshold;
    const auto p = FuseAndProcess(scene, false, 1, c);
    const double expected = std::max(1.0 - (15.0 * M_PI / 180.0) / 0.5, 0.0);  // 0.476
    const SubmapLayers& L = p->processor.layers();
    int checked = 0;
    for (int i = 0; i < L.size_x; ++i)
      for (int j = 0; j < L.size_y; ++j) {
        if (!PatchObserved(L, i, j, 3)) continue;
        ++checked;
        ASSERT_NEAR(L.score.at<float>(i, j), expected, 0.03);
        ASSERT_EQ(L.binary.at<std::uint8_t>(i, j), expected >= threshold ? 1 : 0);
      }
    EXPECT_GT(checked, 1500);
  }
  // a slope beyond the critical value clamps the score at 0 (the max in eq 2.1)
  RayScene steep(testing::InclineScene(35.0, 0.9));
  c.slope_critical_rad = 0.3;
  const auto p = FuseAndProcess(steep, false, 1, c);
  const SubmapLayers& L = p->processor.layers();
  for (int i = 0; i < L.size_x; ++i)
    for (int j = 0; j < L.size_y; ++j)
      if (PatchObserved(L, i, j, 3)) {
        ASSERT_EQ(L.score.at<float>(i, j), 0.0f);
      }
}

// hole filling: observed cells unchanged bit for bit, holes near observed cells filled
// close to the truth, far holes left unknown
TEST(HoleFilling, FillsOnlyHolesInFloat) {
  RayScene scene(testing::InclineScene(15.0, 0.5));
  const auto k = FrontCameraIntrinsics();
  const auto base = StandingBase(0.0, 0.0);
  auto depth = scene.RenderDepth(base * FrontCameraInBase(), k);
  // blank a block of the image: a hole in the map about 0.3 m wide
  for (int v = 100; v < 150; ++v)
    for (int u = 150; u < 270; ++u) depth[v * k.width + u] = 0.0f;
  ElevationMap map;
  map.Configure(ElevationMapConfig{});
  FuseStanding(map, depth, base, 1, false);
  MapProcessor proc;
  MapProcessingConfig config;
  proc.Configure(config, ElevationMapConfig{});
  const ProcessStatus st = proc.Process(map, base.translation().head<2>());
  const SubmapLayers& L = proc.layers();
  EXPECT_GT(st.filled, 100);
  const int reach = static_cast<int>(config.max_fill_distance_m / L.resolution);
  int filled = 0, unknown_inside = 0;
  double worst_fill = 0.0;
  for (int i = 0; i < L.size_x; ++i)
    for (int j = 0; j < L.size_y; ++j) {
      const int kx = L.min_index_x + i, ky = L.min_index_y + j;
      const bool obs = map.InWindow(kx, ky) && map.IsValid(kx, ky);
      ASSERT_EQ(L.observed.at<std::uint8_t>(i, j), obs ? 1 : 0);
      const float h = L.elevation.at<float>(i, j);
      if (obs) {
        ASSERT_EQ(h, map.Height(kx, ky));  // bit for bit
        continue;
      }
      // brute-force distance to the nearest observed cell
      double nearest = 1e9;
      for (int a = std::max(0, i - reach - 1); a <= std::min(L.size_x - 1, i + reach + 1); ++a)
        for (int b = std::max(0, j - reach - 1); b <= std::min(L.size_y - 1, j + reach + 1); ++b)
          if (L.observed.at<std::uint8_t>(a, b)) nearest = std::min(nearest, std::hypot(a - i, b - j));
      const double max_px = config.max_fill_distance_m / L.resolution;
      if (L.known.at<std::uint8_t>(i, j)) {
        ASSERT_LE(nearest, max_px + 1e-6);
        const Eigen::Vector2d c = Centre(L, i, j);
        worst_fill = std::max(worst_fill, std::abs(h - scene.HeightAt(c.x(), c.y())));
        ++filled;
      } else {
        ASSERT_GT(nearest, max_px - 1e-6);
        ASSERT_TRUE(std::isnan(h));
        ASSERT_EQ(L.binary.at<std::uint8_t>(i, j), 0);
        unknown_inside += nearest < 20;
      }
    }
  EXPECT_EQ(filled, st.filled);
  // Telea fills a ramp with weighted boundary values: the error stays below the height
  // change over the fill distance plus a margin (tan 15 deg * 0.1 m = 2.7 cm); an 8-bit
  // round trip or the float bug of OpenCV's Telea would be off by metres
  EXPECT_LT(worst_fill, 0.04);
  EXPECT_GT(unknown_inside, 10);  // the middle of the blanked block stays unknown

  // cross-check against OpenCV's Telea inpainting run in float (heights in mm around the
  // mean: cv::inpaint misbehaves on float values that vary by centimetres around 1)
  const double mean = cv::mean(L.elevation, L.observed)[0];
  cv::Mat holes, src, reference;
  cv::compare(L.observed, 0, holes, cv::CMP_EQ);
  L.elevation.convertTo(src, CV_32F, 1000.0, -1000.0 * mean);
  src.setTo(0.0f, holes);
  cv::inpaint(src, holes, reference, config.inpaint_radius_m / L.resolution, cv::INPAINT_TELEA);
  double worst_diff = 0.0, sum_diff = 0.0, worst_reference = 0.0;
  for (int i = 0; i < L.size_x; ++i)
    for (int j = 0; j < L.size_y; ++j) {
      if (L.observed.at<std::uint8_t>(i, j) || !L.known.at<std::uint8_t>(i, j)) continue;
      const double d = std::abs(L.elevation.at<float>(i, j) - (reference.at<float>(i, j) * 1e-3 + mean));
      worst_diff = std::max(worst_diff, d);
      sum_diff += d;
      const Eigen::Vector2d c = Centre(L, i, j);
      worst_reference =
          std::max(worst_reference, std::abs(reference.at<float>(i, j) * 1e-3 + mean - scene.HeightAt(c.x(), c.y())));
    }
  std::printf(
      "[ info ] fill vs truth worst %.4f m (cv::inpaint %.4f m); fill vs cv::inpaint "
      "mean %.4f worst %.4f m\n",
      worst_fill, worst_reference, sum_diff / filled, worst_diff);
  // the two Telea variants differ in the fill order and weights, not in kind: both stay
  // within the ramp's height change over the fill distance of each other
  EXPECT_LT(sum_diff / filled, 0.015);
  EXPECT_LT(worst_diff, 0.04);
}

}  // namespace
}  // namespace stride::perception
