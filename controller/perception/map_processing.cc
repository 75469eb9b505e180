#include "perception/map_processing.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace stride::perception {
namespace {
constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();
}  // namespace

void ValidateMapProcessingConfig(const MapProcessingConfig& c) {
  auto fail = [](const std::string& m) { throw std::invalid_argument("map_processing: " + m); };
  if (!(c.submap_length_x_m > 0.0 && c.submap_length_y_m > 0.0)) {
    fail("submap_length_x_m and submap_length_y_m must be > 0");
  }
  if (!(c.inpaint_radius_m > 0.0)) fail("inpaint_radius_m must be > 0");
  if (!(c.max_fill_distance_m >= 0.0)) fail("max_fill_distance_m must be >= 0");
  if (!(c.normal_radius_m > 0.0)) fail("normal_radius_m must be > 0 (0.05-0.1)");
  if (c.min_patch_cells < 3) fail("min_patch_cells must be >= 3 (a plane needs 3 points)");
  for (double crit : {c.slope_critical_rad, c.curvature_critical, c.roughness_critical_m, c.step_critical_m,
                      c.uncertainty_critical_m}) {
    if (!(crit > 0.0)) fail("every *_critical value must be > 0");
  }
  for (double w : {c.slope_weight, c.curvature_weight, c.roughness_weight, c.step_weight, c.uncertainty_weight}) {
    if (!(w >= 0.0)) fail("every *_weight must be >= 0");
  }
  if (!(c.filled_uncertainty_m >= 0.0)) fail("filled_uncertainty_m must be >= 0");
  if (!(c.binary_threshold >= 0.0 && c.binary_threshold <= 1.0)) {
    fail("binary_threshold must be in [0, 1]");
  }
}

void MapProcessor::Configure(const MapProcessingConfig& config, const ElevationMapConfig& map_config) {
  ValidateMapProcessingConfig(config);
  ValidateElevationMapConfig(map_config);
  config_ = config;
  const double res = map_config.resolution_m;
  const int map_nx = static_cast<int>(std::lround(map_config.length_x_m / res));
  const int map_ny = static_cast<int>(std::lround(map_config.length_y_m / res));
  SubmapLayers& L = layers_;
  L.resolution = res;
  L.size_x = std::min(map_nx, static_cast<int>(std::lround(config.submap_length_x_m / res)));
  L.size_y = std::min(map_ny, static_cast<int>(std::lround(config.submap_length_y_m / res)));
  const cv::Size size(L.size_y, L.size_x);  // cv::Size(cols, rows)
  L.observed.create(size, CV_8U);
  L.known.create(size, CV_8U);
  L.binary.create(size, CV_8U);
  for (cv::Mat* m : {&L.elevation, &L.variance, &L.normal_x, &L.normal_y, &L.normal_z, &L.slope, &L.curvature,
                     &L.roughness, &L.step, &L.uncertainty, &L.score, &horizontal_, &fill_spread_}) {
    m->create(size, CV_32F);
  }
  ConfigureHoleFilling(config, res);
  ConfigureFeatures(config, res);
  configured_ = true;
}

ProcessStatus MapProcessor::Process(const ElevationMap& map, const Eigen::Vector2d& p_odom_center) {
  ProcessStatus status;
  if (!configured_) return status;
  SubmapLayers& L = layers_;
  L.min_index_x = map.GlobalIndexX(p_odom_center.x()) - L.size_x / 2;
  L.min_index_y = map.GlobalIndexY(p_odom_center.y()) - L.size_y / 2;

  // submap extraction: along a row the map's slots run on by one and wrap at its size_y
  const std::uint8_t* map_valid = map.valid_slots();
  const float* map_height = map.height_slots();
  const float* map_variance = map.variance_slots();
  const float* map_horizontal = map.horizontal_slots();
  const int map_ny = map.size_y();
  for (int i = 0; i < L.size_x; ++i) {
    const int kx = L.min_index_x + i;
    auto* obs = L.observed.ptr<std::uint8_t>(i);
    auto* elev = L.elevation.ptr<float>(i);
    auto* var = L.variance.ptr<float>(i);
    auto* hor = horizontal_.ptr<float>(i);
    const bool row_in = kx >= map.min_index_x() && kx < map.min_index_x() + map.size_x();
    // the first in-window column and the slot of (kx, its ky)
    const int j_lo = std::max(0, map.min_index_y() - L.min_index_y);
    const int j_hi = std::min(L.size_y, map.min_index_y() + map_ny - L.min_index_y);
    int slot = row_in && j_lo < j_hi ? map.Slot(kx, L.min_index_y + j_lo) : 0;
    const int row_start = slot - slot % map_ny;
    for (int j = 0; j < L.size_y; ++j) {
      const bool in = row_in && j >= j_lo && j < j_hi;
      const bool valid = in && map_valid[slot] != 0;
      obs[j] = valid ? 1 : 0;
      elev[j] = valid ? map_height[slot] : kNaN;
      var[j] = valid ? map_variance[slot] : kNaN;
      hor[j] = valid ? map_horizontal[slot] : 0.0f;
      status.observed += valid;
      if (in && ++slot == row_start + map_ny) slot = row_start;
    }
  }
  L.observed.copyTo(L.known);  // same size and type: no allocation
  if (config_.fill_holes && status.observed > 0 && status.observed < L.size_x * L.size_y) {
    FillHoles();
  }
  const float bound_sigma = static_cast<float>(map.config().bound_sigma);
  ComputeFeatures(bound_sigma);

  // counts; the variance of a filled cell is the one whose bound width 2 k sigma is its
  // uncertainty (filled_uncertainty_m plus the height spread around it)
  const float filled_uncertainty = static_cast<float>(config_.filled_uncertainty_m);
  const float inv_bound_width = 1.0f / (2.0f * (bound_sigma > 0.0f ? bound_sigma : 1.0f));
  for (int i = 0; i < L.size_x; ++i) {
    const auto* known = L.known.ptr<std::uint8_t>(i);
    const auto* obs = L.observed.ptr<std::uint8_t>(i);
    const auto* bin = L.binary.ptr<std::uint8_t>(i);
    const float* spread = fill_spread_.ptr<float>(i);
    float* var = L.variance.ptr<float>(i);
    for (int j = 0; j < L.size_y; ++j) {
      status.known += known[j];
      status.safe += bin[j];
      if (known[j] && !obs[j]) {
        const float sigma = (filled_uncertainty + spread[j]) * inv_bound_width;
        var[j] = sigma * sigma;
      }
    }
  }
  status.filled = status.known - status.observed;
  return status;
}

float MapProcessor::Sample(const cv::Mat& layer, const Eigen::Vector2d& p) const {
  const SubmapLayers& L = layers_;
  const int i = static_cast<int>(std::floor(p.x() / L.resolution)) - L.min_index_x;
  const int j = static_cast<int>(std::floor(p.y() / L.resolution)) - L.min_index_y;
  if (i < 0 || j < 0 || i >= L.size_x || j >= L.size_y) return kNaN;
  if (layer.type() == CV_8U) return layer.at<std::uint8_t>(i, j);
  return layer.at<float>(i, j);
}

}  // namespace stride::perception
