#include "perception/perception_config.h"

#include <stdexcept>

#include "config/strict_field.h"

namespace stride::perception {
namespace {

PerceptionConfig ReadRoot(const YAML::Node& root, const std::string& file) {
  config::StrictMap top(root, file, "");
  PerceptionConfig c;
  c.elevation_map = ReadElevationMapConfig(top.Map("elevation_map"));
  c.map_processing = ReadMapProcessingConfig(top.Map("map_processing"));
  c.map_drift_correction = ReadMapDriftCorrectionConfig(top.Map("map_drift_correction"));
  top.Finish();
  return c;
}

}  // namespace

ElevationMapConfig ReadElevationMapConfig(const config::StrictMap& m) {
  ElevationMapConfig c;
  STRIDE_READ(m, c, length_x_m, config::Positive());
  STRIDE_READ(m, c, length_y_m, config::Positive());
  STRIDE_READ(m, c, resolution_m, config::Positive());
  STRIDE_READ(m, c, sensor_baseline_m, config::Positive());
  STRIDE_READ(m, c, sensor_sigma_disparity_px, config::Positive());
  STRIDE_READ(m, c, sensor_lateral_sigma_px, config::NonNegative());
  STRIDE_READ(m, c, min_range_m, config::NonNegative());
  STRIDE_READ(m, c, max_range_m, config::Positive());
  STRIDE_READ(m, c, pixel_stride, 1, 64);
  STRIDE_READ(m, c, min_height_relative_m, config::Finite());
  STRIDE_READ(m, c, max_height_relative_m, config::Finite());
  STRIDE_READ(m, c, mahalanobis_threshold, config::Positive());
  STRIDE_READ(m, c, multi_height_noise_m2, config::NonNegative());
  STRIDE_READ(m, c, min_variance_m2, config::Positive());
  STRIDE_READ(m, c, max_variance_m2, config::Positive());
  STRIDE_READ(m, c, bound_sigma, config::NonNegative());
  STRIDE_READ(m, c, self_filter_margin_m, config::NonNegative());
  STRIDE_READ(m, c, visibility_cleanup);
  STRIDE_READ(m, c, visibility_pixel_stride, 1, 64);
  STRIDE_READ(m, c, visibility_margin_m, config::NonNegative());
  m.Finish();
  m.CheckValid([&] { ValidateElevationMapConfig(c); });
  return c;
}

MapProcessingConfig ReadMapProcessingConfig(const config::StrictMap& m) {
  MapProcessingConfig c;
  STRIDE_READ(m, c, submap_length_x_m, config::Positive());
  STRIDE_READ(m, c, submap_length_y_m, config::Positive());
  STRIDE_READ(m, c, fill_holes);
  STRIDE_READ(m, c, inpaint_radius_m, config::Positive());
  STRIDE_READ(m, c, max_fill_distance_m, config::NonNegative());
  STRIDE_READ(m, c, normal_radius_m, config::Positive());
  STRIDE_READ(m, c, min_patch_cells, 3, 10000);
  STRIDE_READ(m, c, slope_weight, config::NonNegative());
  STRIDE_READ(m, c, slope_critical_rad, config::Positive());
  STRIDE_READ(m, c, curvature_weight, config::NonNegative());
  STRIDE_READ(m, c, curvature_critical, config::Positive());
  STRIDE_READ(m, c, roughness_weight, config::NonNegative());
  STRIDE_READ(m, c, roughness_critical_m, config::Positive());
  STRIDE_READ(m, c, step_weight, config::NonNegative());
  STRIDE_READ(m, c, step_critical_m, config::Positive());
  STRIDE_READ(m, c, uncertainty_weight, config::NonNegative());
  STRIDE_READ(m, c, uncertainty_critical_m, config::Positive());
  STRIDE_READ(m, c, filled_uncertainty_m, config::NonNegative());
  STRIDE_READ(m, c, binary_threshold, config::Closed(0.0, 1.0));
  STRIDE_READ(m, c, unknown_is_unsafe);
  m.Finish();
  m.CheckValid([&] { ValidateMapProcessingConfig(c); });
  return c;
}

MapDriftCorrectionConfig ReadMapDriftCorrectionConfig(const config::StrictMap& m) {
  MapDriftCorrectionConfig c;
  STRIDE_READ(m, c, enabled);
  STRIDE_READ(m, c, gain, config::OpenClosed(0.0, 1.0));
  STRIDE_READ(m, c, rate_gain, config::Closed(0.0, 10.0));
  STRIDE_READ(m, c, deadband_m, config::Closed(0.0, 0.1));
  STRIDE_READ(m, c, max_rate_mps, config::Closed(1e-6, 1.0));
  STRIDE_READ(m, c, max_dt_s, config::Closed(1e-3, 10.0));
  STRIDE_READ(m, c, max_residual_m, config::Closed(1e-3, 1.0));
  STRIDE_READ(m, c, max_cell_variance_m2, config::Closed(1e-9, 1.0));
  STRIDE_READ(m, c, neighbourhood_radius_m, config::Closed(0.0, 0.5));
  STRIDE_READ(m, c, max_local_spread_m, config::Closed(1e-4, 1.0));
  STRIDE_READ(m, c, min_feet, 1, kDriftFeet);
  m.Finish();
  m.CheckValid([&] { ValidateMapDriftCorrectionConfig(c); });
  return c;
}

PerceptionConfig LoadPerceptionConfigFile(const std::string& path) {
  return ReadRoot(config::LoadYamlFile(path), path);
}

PerceptionConfig LoadPerceptionConfigString(const std::string& yaml, const std::string& name) {
  return ReadRoot(config::LoadYamlString(yaml, name), name);
}

}  // namespace stride::perception
