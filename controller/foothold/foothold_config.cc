#include "foothold/foothold_config.h"

#include <cmath>
#include <stdexcept>

namespace stride::foothold {
namespace {

Eigen::Vector2d ReadVector2(const config::StrictMap& m, const std::string& key) {
  const std::vector<double> v = m.RequiredVector(key, 2);
  return {v[0], v[1]};
}

void Require(bool condition, const std::string& message) {
  if (!condition) throw std::invalid_argument("foothold config: " + message);
}

FootholdConfig ReadRoot(const YAML::Node& root, const std::string& file) {
  config::StrictMap top(root, file, "");
  FootholdConfig c = ReadFootholdConfig(top.Map("foothold"));
  top.Finish();
  return c;
}

}  // namespace

void Validate(const FootholdConfig& c) {
  Require(c.default_offset_lf_m.allFinite(), "default_offset_lf_m must be finite");
  Require(c.feedforward_stance_fraction >= 0.0 && c.feedforward_stance_fraction <= 2.0,
          "feedforward_stance_fraction must be in [0, 2] (0.5 is the usual value)");
  Require(std::isfinite(c.feedback_gain) && c.feedback_gain >= 0.0, "feedback_gain must be >= 0");
  Require(c.gravity_mps2 > 0.0, "gravity_mps2 must be > 0");
  Require(c.edge_sigma_m > 0.0, "edge_sigma_m must be > 0");
  Require(c.edge_peak_shift_m >= 0.0, "edge_peak_shift_m must be >= 0");
  Require(c.step_over_critical_distance_m >= 0.0, "step_over_critical_distance_m must be >= 0");
  Require(c.step_over_distance_m >= 0.0, "step_over_distance_m must be >= 0");
  Require((c.corrected_weight.array() >= 0.0).all() && (c.previous_weight.array() >= 0.0).all(),
          "corrected_weight and previous_weight must be >= 0");
  Require(((c.corrected_weight + c.previous_weight).array() > 0.0).all(),
          "corrected_weight + previous_weight must be > 0 per axis (positive definite QP)");
  Require(c.max_leg_length_m > 0.0, "max_leg_length_m must be > 0");
  Require(c.min_polygon_radius_m > 0.0 && c.min_polygon_radius_m <= c.max_polygon_radius_m,
          "need 0 < min_polygon_radius_m <= max_polygon_radius_m");
  Require(c.polygon_num_edges >= 3 && c.polygon_num_edges <= 64,
          "polygon_num_edges must be in [3, 64]");
  Require(c.plane_collinear_tolerance_m2 > 0.0, "plane_collinear_tolerance_m2 must be > 0");
}

FootholdConfig ReadFootholdConfig(const config::StrictMap& m) {
  FootholdConfig c;
  c.default_offset_lf_m = ReadVector2(m, "default_offset_lf_m");
  c.feedforward_stance_fraction = m.Required<double>("feedforward_stance_fraction");
  c.feedback_gain = m.Required<double>("feedback_gain");
  c.gravity_mps2 = m.Required<double>("gravity_mps2");
  c.terrain_correction = m.Required<bool>("terrain_correction");
  c.edge_sigma_m = m.Required<double>("edge_sigma_m");
  c.edge_peak_shift_m = m.Required<double>("edge_peak_shift_m");
  c.step_over_critical_distance_m = m.Required<double>("step_over_critical_distance_m");
  c.step_over_distance_m = m.Required<double>("step_over_distance_m");
  c.corrected_weight = ReadVector2(m, "corrected_weight");
  c.previous_weight = ReadVector2(m, "previous_weight");
  c.max_leg_length_m = m.Required<double>("max_leg_length_m");
  c.min_polygon_radius_m = m.Required<double>("min_polygon_radius_m");
  c.max_polygon_radius_m = m.Required<double>("max_polygon_radius_m");
  c.polygon_num_edges = m.Required<int>("polygon_num_edges");
  c.plane_collinear_tolerance_m2 = m.Required<double>("plane_collinear_tolerance_m2");
  m.Finish();
  m.CheckValid([&] { Validate(c); });
  return c;
}

FootholdConfig LoadFootholdConfigFile(const std::string& path) {
  return ReadRoot(config::LoadYamlFile(path), path);
}

FootholdConfig LoadFootholdConfigString(const std::string& yaml, const std::string& name) {
  return ReadRoot(config::LoadYamlString(yaml, name), name);
}

}  // namespace stride::foothold
