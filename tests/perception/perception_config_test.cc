#include "perception/perception_config.h"

#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

namespace stride::perception {
namespace {

const std::string kDefaults = std::string(STRIDE_SOURCE_DIR) + "/config/perception/perception.yaml";

std::string ReadText(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// the shipped YAML and the struct defaults must not contradict each other
TEST(PerceptionConfig, ShippedDefaultsMatchStructDefaults) {
  const PerceptionConfig c = LoadPerceptionConfigFile(kDefaults);
  const ElevationMapConfig m;
  const auto& e = c.elevation_map;
  EXPECT_EQ(e.length_x_m, m.length_x_m);
  EXPECT_EQ(e.length_y_m, m.length_y_m);
  EXPECT_EQ(e.resolution_m, m.resolution_m);
  EXPECT_EQ(e.sensor_baseline_m, m.sensor_baseline_m);
  EXPECT_EQ(e.sensor_sigma_disparity_px, m.sensor_sigma_disparity_px);
  EXPECT_EQ(e.sensor_lateral_sigma_px, m.sensor_lateral_sigma_px);
  EXPECT_EQ(e.min_range_m, m.min_range_m);
  EXPECT_EQ(e.max_range_m, m.max_range_m);
  EXPECT_EQ(e.pixel_stride, m.pixel_stride);
  EXPECT_EQ(e.min_height_relative_m, m.min_height_relative_m);
  EXPECT_EQ(e.max_height_relative_m, m.max_height_relative_m);
  EXPECT_EQ(e.mahalanobis_threshold, m.mahalanobis_threshold);
  EXPECT_EQ(e.multi_height_noise_m2, m.multi_height_noise_m2);
  EXPECT_EQ(e.min_variance_m2, m.min_variance_m2);
  EXPECT_EQ(e.max_variance_m2, m.max_variance_m2);
  EXPECT_EQ(e.bound_sigma, m.bound_sigma);
  EXPECT_EQ(e.self_filter_margin_m, m.self_filter_margin_m);
  EXPECT_EQ(e.visibility_cleanup, m.visibility_cleanup);
  EXPECT_EQ(e.visibility_pixel_stride, m.visibility_pixel_stride);
  EXPECT_EQ(e.visibility_margin_m, m.visibility_margin_m);
  const MapProcessingConfig q;
  const auto& p = c.map_processing;
  EXPECT_EQ(p.submap_length_x_m, q.submap_length_x_m);
  EXPECT_EQ(p.submap_length_y_m, q.submap_length_y_m);
  EXPECT_EQ(p.fill_holes, q.fill_holes);
  EXPECT_EQ(p.inpaint_radius_m, q.inpaint_radius_m);
  EXPECT_EQ(p.max_fill_distance_m, q.max_fill_distance_m);
  EXPECT_EQ(p.normal_radius_m, q.normal_radius_m);
  EXPECT_EQ(p.min_patch_cells, q.min_patch_cells);
  EXPECT_EQ(p.slope_weight, q.slope_weight);
  EXPECT_EQ(p.slope_critical_rad, q.slope_critical_rad);
  EXPECT_EQ(p.curvature_weight, q.curvature_weight);
  EXPECT_EQ(p.curvature_critical, q.curvature_critical);
  EXPECT_EQ(p.roughness_weight, q.roughness_weight);
  EXPECT_EQ(p.roughness_critical_m, q.roughness_critical_m);
  EXPECT_EQ(p.step_weight, q.step_weight);
  EXPECT_EQ(p.step_critical_m, q.step_critical_m);
  EXPECT_EQ(p.uncertainty_weight, q.uncertainty_weight);
  EXPECT_EQ(p.uncertainty_critical_m, q.uncertainty_critical_m);
  EXPECT_EQ(p.filled_uncertainty_m, q.filled_uncertainty_m);
  EXPECT_EQ(p.binary_threshold, q.binary_threshold);
  EXPECT_EQ(p.unknown_is_unsafe, q.unknown_is_unsafe);
}

std::string Replace(std::string text, const std::string& from, const std::string& to) {
  const size_t at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  return text.replace(at, from.size(), to);
}

TEST(PerceptionConfig, TypoMissingAndInvalidKeysAreErrorsWithLocation) {
  const std::string text = ReadText(kDefaults);
  try {
    LoadPerceptionConfigString(Replace(text, "resolution_m:", "resolutoin_m:"), "p.yaml");
    FAIL() << "typo accepted";
  } catch (const config::ConfigError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("p.yaml:"), std::string::npos) << what;
    EXPECT_NE(what.find("resolution_m"), std::string::npos) << what;
  }
  try {  // an extra key
    LoadPerceptionConfigString(Replace(text, "  fill_holes: true", "  fill_holes: true\n  fill_hole: true"), "p.yaml");
    FAIL() << "unknown key accepted";
  } catch (const config::ConfigError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("p.yaml:"), std::string::npos) << what;
    EXPECT_NE(what.find("fill_hole'"), std::string::npos) << what;
    EXPECT_NE(what.find("p.yaml:28:"), std::string::npos) << what;
  }
  EXPECT_THROW(LoadPerceptionConfigString(Replace(text, "  step_weight: 0.5", ""), "p.yaml"), config::ConfigError);
  try {
    LoadPerceptionConfigString(Replace(text, "normal_radius_m: 0.06", "normal_radius_m: -1"), "p.yaml");
    FAIL() << "invalid value accepted";
  } catch (const config::ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("normal_radius_m"), std::string::npos) << e.what();
  }
}

// Each number is range-checked where it is read, so the error names the line of the bad key
// (not only the section): a NaN, a negative and a zero where each is out of range.
TEST(PerceptionConfig, AnOutOfRangeNumberNamesItsLineAndKey) {
  const std::string text = ReadText(kDefaults);
  struct Case {
    std::string from, to, key;
  };
  for (const Case& c :
       {Case{"resolution_m: 0.02 ", "resolution_m: .nan ", "resolution_m"},
        Case{"bound_sigma: 2.0 ", "bound_sigma: -1.0 ", "bound_sigma"},
        Case{"pixel_stride: 1 ", "pixel_stride: 0 ", "pixel_stride"},
        Case{"binary_threshold: 0.5 ", "binary_threshold: 1.5 ", "binary_threshold"},
        Case{"step_critical_m: 0.12", "step_critical_m: 0", "step_critical_m"}, Case{"gain: 0.2 ", "gain: 0 ", "gain"},
        Case{"gain: 0.2 ", "gain: 1.5 ", "gain"}, Case{"max_rate_mps: 0.05 ", "max_rate_mps: -0.05 ", "max_rate_mps"},
        Case{"min_feet: 1 ", "min_feet: 5 ", "min_feet"}, Case{"rate_gain: 0.0 ", "rate_gain: -0.1 ", "rate_gain"},
        Case{"deadband_m: 0.005 ", "deadband_m: 0.5 ", "deadband_m"}}) {
    const std::string bad = Replace(text, c.from, c.to);
    ASSERT_NE(bad, text) << c.from;
    size_t line = 1;
    for (size_t i = 0; i < bad.find(c.to); ++i) line += bad[i] == '\n';
    try {
      LoadPerceptionConfigString(bad, "p.yaml");
      ADD_FAILURE() << c.to << " accepted";
    } catch (const config::ConfigError& e) {
      const std::string what = e.what();
      EXPECT_NE(what.find("p.yaml:" + std::to_string(line) + ":"), std::string::npos) << what;
      EXPECT_NE(what.find(c.key), std::string::npos) << what;
    }
  }
}

TEST(PerceptionConfig, DefaultsEqualTheShippedFile) {
  const PerceptionConfig c = LoadPerceptionConfigFile(kDefaults);
  EXPECT_TRUE(c.elevation_map == ElevationMapConfig{});
  EXPECT_TRUE(c.map_processing == MapProcessingConfig{});
  EXPECT_TRUE(c.map_drift_correction == MapDriftCorrectionConfig{});
}

TEST(PerceptionConfig, TheDriftCorrectionSectionIsRequiredAndStrict) {
  const std::string text = ReadText(kDefaults);
  EXPECT_THROW(LoadPerceptionConfigString(Replace(text, "  enabled: true", ""), "p.yaml"), config::ConfigError);
  try {
    LoadPerceptionConfigString(Replace(text, "  max_local_spread_m:", "  max_local_sprad_m:"), "p.yaml");
    FAIL() << "typo accepted";
  } catch (const config::ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("max_local_spread_m"), std::string::npos) << e.what();
  }
  const PerceptionConfig off = LoadPerceptionConfigString(Replace(text, "  enabled: true", "  enabled: false"), "p");
  EXPECT_FALSE(off.map_drift_correction.enabled);
}

}  // namespace
}  // namespace stride::perception
