#include "perception/perception_config.h"

#include <stdexcept>

namespace stride::perception {
namespace {

PerceptionConfig ReadRoot(const YAML::Node& root, const std::string& file) {
  config::StrictMap top(root, file, "");
  PerceptionConfig c;
  c.elevation_map = ReadElevationMapConfig(top.Map("elevation_map"));
  c.map_processing = ReadMapProcessingConfig(top.Map("map_processing"));
  top.Finish();
  return c;
}

}  // namespace

ElevationMapConfig ReadElevationMapConfig(const config::StrictMap& m) {
  ElevationMapConfig c;
  c.length_x_m = m.Required<double>("length_x_m");
  c.length_y_m = m.Required<double>("length_y_m");
  c.resolution_m = m.Required<double>("resolution_m");
  c.sensor_baseline_m = m.Required<double>("sensor_baseline_m");
  c.sensor_sigma_disparity_px = m.Required<double>("sensor_sigma_disparity_px");
  c.sensor_lateral_sigma_px = m.Required<double>("sensor_lateral_sigma_px");
  c.min_range_m = m.Required<double>("min_range_m");
  c.max_range_m = m.Required<double>("max_range_m");
  c.pixel_stride = m.Required<int>("pixel_stride");
  c.min_height_relative_m = m.Required<double>("min_height_relative_m");
  c.max_height_relative_m = m.Required<double>("max_height_relative_m");
  c.mahalanobis_threshold = m.Required<double>("mahalanobis_threshold");
  c.multi_height_noise_m2 = m.Required<double>("multi_height_noise_m2");
  c.min_variance_m2 = m.Required<double>("min_variance_m2");
  c.max_variance_m2 = m.Required<double>("max_variance_m2");
  c.bound_sigma = m.Required<double>("bound_sigma");
  c.self_filter_margin_m = m.Required<double>("self_filter_margin_m");
  c.visibility_cleanup = m.Required<bool>("visibility_cleanup");
  c.visibility_pixel_stride = m.Required<int>("visibility_pixel_stride");
  c.visibility_margin_m = m.Required<double>("visibility_margin_m");
  m.Finish();
  m.CheckValid([&] { ValidateElevationMapConfig(c); });
  return c;
}

MapProcessingConfig ReadMapProcessingConfig(const config::StrictMap& m) {
  MapProcessingConfig c;
  c.submap_length_x_m = m.Required<double>("submap_length_x_m");
  c.submap_length_y_m = m.Required<double>("submap_length_y_m");
  c.fill_holes = m.Required<bool>("fill_holes");
  c.inpaint_radius_m = m.Required<double>("inpaint_radius_m");
  c.max_fill_distance_m = m.Required<double>("max_fill_distance_m");
  c.normal_radius_m = m.Required<double>("normal_radius_m");
  c.min_patch_cells = m.Required<int>("min_patch_cells");
  c.slope_weight = m.Required<double>("slope_weight");
  c.slope_critical_rad = m.Required<double>("slope_critical_rad");
  c.curvature_weight = m.Required<double>("curvature_weight");
  c.curvature_critical = m.Required<double>("curvature_critical");
  c.roughness_weight = m.Required<double>("roughness_weight");
  c.roughness_critical_m = m.Required<double>("roughness_critical_m");
  c.step_weight = m.Required<double>("step_weight");
  c.step_critical_m = m.Required<double>("step_critical_m");
  c.uncertainty_weight = m.Required<double>("uncertainty_weight");
  c.uncertainty_critical_m = m.Required<double>("uncertainty_critical_m");
  c.filled_uncertainty_m = m.Required<double>("filled_uncertainty_m");
  c.binary_threshold = m.Required<double>("binary_threshold");
  c.unknown_is_unsafe = m.Required<bool>("unknown_is_unsafe");
  m.Finish();
  m.CheckValid([&] { ValidateMapProcessingConfig(c); });
  return c;
}

PerceptionConfig LoadPerceptionConfigFile(const std::string& path) {
  return ReadRoot(config::LoadYamlFile(path), path);
}

PerceptionConfig LoadPerceptionConfigString(const std::string& yaml, const std::string& name) {
  return ReadRoot(config::LoadYamlString(yaml, name), name);
}

}  // namespace stride::perception
