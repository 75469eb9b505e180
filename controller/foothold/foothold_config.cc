#include "foothold/foothold_config.h"

#include <cmath>
#include <stdexcept>

#include "config/strict_field.h"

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
  Require(std::isfinite(c.step_over_hysteresis_m) && c.step_over_hysteresis_m >= 0.0,
          "step_over_hysteresis_m must be >= 0");
  Require(c.step_over_latch_phase >= 0.0 && c.step_over_latch_phase <= 1.0,
          "step_over_latch_phase must be in [0, 1] (1: off)");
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
  Require(std::isfinite(c.hold_margin_m) && c.hold_margin_m >= c.placement_clearance_m,
          "hold_margin_m must be >= placement_clearance_m (a held foot needs its own room)");
  Require(c.plane_collinear_tolerance_m2 > 0.0, "plane_collinear_tolerance_m2 must be > 0");
}

FootholdConfig ReadFootholdConfig(const config::StrictMap& m) {
  FootholdConfig c;
  STRIDE_READ(m, c, default_offset_lf_m);
  STRIDE_READ(m, c, feedforward_stance_fraction, config::Closed(0, 2));
  STRIDE_READ(m, c, feedback_gain, config::NonNegative());
  STRIDE_READ(m, c, gravity_mps2, config::Positive());
  STRIDE_READ(m, c, terrain_correction);
  STRIDE_READ(m, c, edge_sigma_m, config::Positive());
  STRIDE_READ(m, c, edge_peak_shift_m, config::NonNegative());
  c.edge_rule = ReadEdgeRule(m, "edge_rule");
  STRIDE_READ(m, c, step_over_critical_distance_m, config::NonNegative());
  STRIDE_READ(m, c, step_over_distance_m, config::NonNegative());
  STRIDE_READ(m, c, step_over_hysteresis_m, config::NonNegative());
  STRIDE_READ(m, c, step_over_latch_phase, config::Closed(0, 1));
  STRIDE_READ(m, c, edge_lookahead_m, config::NonNegative());
  STRIDE_READ(m, c, edge_reach_check);
  STRIDE_READ(m, c, max_pair_rise_m, config::NonNegative());
  STRIDE_READ(m, c, catch_up_pair_rise_m, config::NonNegative());
  STRIDE_READ(m, c, hold_margin_m, config::NonNegative());
  STRIDE_READ(m, c, step_over_safe_landing);
  STRIDE_READ(m, c, corrected_weight, config::NonNegative());
  STRIDE_READ(m, c, previous_weight, config::NonNegative());
  STRIDE_READ(m, c, max_leg_length_m, config::Positive());
  STRIDE_READ(m, c, min_leg_length_m, config::Positive());
  STRIDE_READ(m, c, min_polygon_radius_m, config::Positive());
  STRIDE_READ(m, c, max_polygon_radius_m, config::Positive());
  STRIDE_READ(m, c, polygon_num_edges, 3, 64);
  STRIDE_READ(m, c, placement_clearance_m, config::NonNegative());
  STRIDE_READ(m, c, plane_collinear_tolerance_m2, config::Positive());
  m.Finish();
  m.CheckValid([&] { Validate(c); });
  return c;
}

FootholdConfig LoadFootholdConfigFile(const std::string& path) { return ReadRoot(config::LoadYamlFile(path), path); }

FootholdConfig LoadFootholdConfigString(const std::string& yaml, const std::string& name) {
  return ReadRoot(config::LoadYamlString(yaml, name), name);
}

}  // namespace stride::foothold
