#include "perception/perception_config.h"

#include <stdexcept>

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
  c.length_x_m = m.RequiredNumber("length_x_m", config::Positive());
  c.length_y_m = m.RequiredNumber("length_y_m", config::Positive());
  c.resolution_m = m.RequiredNumber("resolution_m", config::Positive());
  c.sensor_baseline_m = m.RequiredNumber("sensor_baseline_m", config::Positive());
  c.sensor_sigma_disparity_px = m.RequiredNumber("sensor_sigma_disparity_px", config::Positive());
  c.sensor_lateral_sigma_px = m.RequiredNumber("sensor_lateral_sigma_px", config::NonNegative());
  c.min_range_m = m.RequiredNumber("min_range_m", config::NonNegative());
  c.max_range_m = m.RequiredNumber("max_range_m", config::Positive());
  c.pixel_stride = m.RequiredInt("pixel_stride", 1, 64);
  c.min_height_relative_m = m.RequiredNumber("min_height_relative_m", config::Finite());
  c.max_height_relative_m = m.RequiredNumber("max_height_relative_m", config::Finite());
  c.mahalanobis_threshold = m.RequiredNumber("mahalanobis_threshold", config::Positive());
  c.multi_height_noise_m2 = m.RequiredNumber("multi_height_noise_m2", config::NonNegative());
  c.min_variance_m2 = m.RequiredNumber("min_variance_m2", config::Positive());
  c.max_variance_m2 = m.RequiredNumber("max_variance_m2", config::Positive());
  c.bound_sigma = m.RequiredNumber("bound_sigma", config::NonNegative());
  c.self_filter_margin_m = m.RequiredNumber("self_filter_margin_m", config::NonNegative());
  c.visibility_cleanup = m.Required<bool>("visibility_cleanup");
  c.visibility_pixel_stride = m.RequiredInt("visibility_pixel_stride", 1, 64);
  c.visibility_margin_m = m.RequiredNumber("visibility_margin_m", config::NonNegative());
  m.Finish();
  m.CheckValid([&] { ValidateElevationMapConfig(c); });
  return c;
}

MapProcessingConfig ReadMapProcessingConfig(const config::StrictMap& m) {
  MapProcessingConfig c;
  c.submap_length_x_m = m.RequiredNumber("submap_length_x_m", config::Positive());
  c.submap_length_y_m = m.RequiredNumber("submap_length_y_m", config::Positive());
  c.fill_holes = m.Required<bool>("fill_holes");
  c.inpaint_radius_m = m.RequiredNumber("inpaint_radius_m", config::Positive());
  c.max_fill_distance_m = m.RequiredNumber("max_fill_distance_m", config::NonNegative());
  c.normal_radius_m = m.RequiredNumber("normal_radius_m", config::Positive());
  c.min_patch_cells = m.RequiredInt("min_patch_cells", 3, 10000);
  c.slope_weight = m.RequiredNumber("slope_weight", config::NonNegative());
  c.slope_critical_rad = m.RequiredNumber("slope_critical_rad", config::Positive());
  c.curvature_weight = m.RequiredNumber("curvature_weight", config::NonNegative());
  c.curvature_critical = m.RequiredNumber("curvature_critical", config::Positive());
  c.roughness_weight = m.RequiredNumber("roughness_weight", config::NonNegative());
  c.roughness_critical_m = m.RequiredNumber("roughness_critical_m", config::Positive());
  c.step_weight = m.RequiredNumber("step_weight", config::NonNegative());
  c.step_critical_m = m.RequiredNumber("step_critical_m", config::Positive());
  c.uncertainty_weight = m.RequiredNumber("uncertainty_weight", config::NonNegative());
  c.uncertainty_critical_m = m.RequiredNumber("uncertainty_critical_m", config::Positive());
  c.filled_uncertainty_m = m.RequiredNumber("filled_uncertainty_m", config::NonNegative());
  c.binary_threshold = m.RequiredNumber("binary_threshold", config::Closed(0.0, 1.0));
  c.unknown_is_unsafe = m.Required<bool>("unknown_is_unsafe");
  m.Finish();
  m.CheckValid([&] { ValidateMapProcessingConfig(c); });
  return c;
}

MapDriftCorrectionConfig ReadMapDriftCorrectionConfig(const config::StrictMap& m) {
  MapDriftCorrectionConfig c;
  c.enabled = m.Required<bool>("enabled");
  c.gain = m.RequiredNumber("gain", config::OpenClosed(0.0, 1.0));
  c.rate_gain = m.RequiredNumber("rate_gain", config::Closed(0.0, 10.0));
  c.deadband_m = m.RequiredNumber("deadband_m", config::Closed(0.0, 0.1));
  c.max_rate_mps = m.RequiredNumber("max_rate_mps", config::Closed(1e-6, 1.0));
  c.max_dt_s = m.RequiredNumber("max_dt_s", config::Closed(1e-3, 10.0));
  c.max_residual_m = m.RequiredNumber("max_residual_m", config::Closed(1e-3, 1.0));
  c.max_cell_variance_m2 = m.RequiredNumber("max_cell_variance_m2", config::Closed(1e-9, 1.0));
  c.neighbourhood_radius_m = m.RequiredNumber("neighbourhood_radius_m", config::Closed(0.0, 0.5));
  c.max_local_spread_m = m.RequiredNumber("max_local_spread_m", config::Closed(1e-4, 1.0));
  c.min_feet = m.RequiredInt("min_feet", 1, kDriftFeet);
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
