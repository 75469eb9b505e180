#include "foothold/foothold_config.h"

#include <cmath>
#include <stdexcept>

namespace stride::foothold {
namespace {

void Require(bool condition, const std::string& message) {
  if (!condition) throw std::invalid_argument("foothold config: " + message);
}

EdgeRule ReadEdgeRule(const config::StrictMap& m, const std::string& key) {
  const auto text = m.Required<std::string>(key);
  for (const EdgeRule rule : {EdgeRule::kPreviousDistance, EdgeRule::kDesiredSide}) {
    if (text == ToString(rule)) return rule;
  }
  m.Fail(key, "'" + m.KeyPath(key) + "' = '" + text + "' must be previous_distance or desired_side");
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
  Require(c.edge_lookahead_m >= 0.0, "edge_lookahead_m must be >= 0");
  Require(std::isfinite(c.max_pair_rise_m) && c.max_pair_rise_m >= 0.0, "max_pair_rise_m must be >= 0");
  Require(std::isfinite(c.catch_up_pair_rise_m) && c.catch_up_pair_rise_m >= 0.0 &&
              (c.max_pair_rise_m == 0.0 || c.catch_up_pair_rise_m <= c.max_pair_rise_m),
          "catch_up_pair_rise_m must be in [0, max_pair_rise_m]");
  Require((c.corrected_weight.array() >= 0.0).all() && (c.previous_weight.array() >= 0.0).all(),
          "corrected_weight and previous_weight must be >= 0");
  Require(((c.corrected_weight + c.previous_weight).array() > 0.0).all(),
          "corrected_weight + previous_weight must be > 0 per axis (positive definite QP)");
  Require(c.max_leg_length_m > 0.0, "max_leg_length_m must be > 0");
  Require(c.min_leg_length_m > 0.0 && c.min_leg_length_m < c.max_leg_length_m,
          "need 0 < min_leg_length_m < max_leg_length_m");
  Require(c.min_polygon_radius_m > 0.0 && c.min_polygon_radius_m <= c.max_polygon_radius_m,
          "need 0 < min_polygon_radius_m <= max_polygon_radius_m");
  Require(c.polygon_num_edges >= 3 && c.polygon_num_edges <= 64, "polygon_num_edges must be in [3, 64]");
  Require(c.placement_clearance_m >= 0.0, "placement_clearance_m must be >= 0");
  Require(c.plane_collinear_tolerance_m2 > 0.0, "plane_collinear_tolerance_m2 must be > 0");
}

FootholdConfig ReadFootholdConfig(const config::StrictMap& m) {
  FootholdConfig c;
  c.default_offset_lf_m = m.RequiredEigen<2>("default_offset_lf_m");
  c.feedforward_stance_fraction = m.RequiredNumber("feedforward_stance_fraction", config::Closed(0, 2));
  c.feedback_gain = m.RequiredNumber("feedback_gain", config::NonNegative());
  c.gravity_mps2 = m.RequiredNumber("gravity_mps2", config::Positive());
  c.terrain_correction = m.Required<bool>("terrain_correction");
  c.edge_sigma_m = m.RequiredNumber("edge_sigma_m", config::Positive());
  c.edge_peak_shift_m = m.RequiredNumber("edge_peak_shift_m", config::NonNegative());
  c.edge_rule = ReadEdgeRule(m, "edge_rule");
  c.step_over_critical_distance_m = m.RequiredNumber("step_over_critical_distance_m", config::NonNegative());
  c.step_over_distance_m = m.RequiredNumber("step_over_distance_m", config::NonNegative());
  c.edge_lookahead_m = m.RequiredNumber("edge_lookahead_m", config::NonNegative());
  c.edge_reach_check = m.Required<bool>("edge_reach_check");
  c.max_pair_rise_m = m.RequiredNumber("max_pair_rise_m", config::NonNegative());
  c.catch_up_pair_rise_m = m.RequiredNumber("catch_up_pair_rise_m", config::NonNegative());
  c.step_over_safe_landing = m.Required<bool>("step_over_safe_landing");
  c.corrected_weight = m.RequiredEigen<2>("corrected_weight", config::NonNegative());
  c.previous_weight = m.RequiredEigen<2>("previous_weight", config::NonNegative());
  c.max_leg_length_m = m.RequiredNumber("max_leg_length_m", config::Positive());
  c.min_leg_length_m = m.RequiredNumber("min_leg_length_m", config::Positive());
  c.min_polygon_radius_m = m.RequiredNumber("min_polygon_radius_m", config::Positive());
  c.max_polygon_radius_m = m.RequiredNumber("max_polygon_radius_m", config::Positive());
  c.polygon_num_edges = m.RequiredInt("polygon_num_edges", 3, 64);
  c.placement_clearance_m = m.RequiredNumber("placement_clearance_m", config::NonNegative());
  c.plane_collinear_tolerance_m2 = m.RequiredNumber("plane_collinear_tolerance_m2", config::Positive());
  m.Finish();
  m.CheckValid([&] { Validate(c); });
  return c;
}

FootholdConfig LoadFootholdConfigFile(const std::string& path) { return ReadRoot(config::LoadYamlFile(path), path); }

FootholdConfig LoadFootholdConfigString(const std::string& yaml, const std::string& name) {
  return ReadRoot(config::LoadYamlString(yaml, name), name);
}

}  // namespace stride::foothold
