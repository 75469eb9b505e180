#include "foothold/foothold_config.h"

#include <gtest/gtest.h>

#include <fstream>
#include <initializer_list>
#include <sstream>

#include "test_support/test_paths.h"

namespace stride::foothold {
namespace {

std::string ReadText(const std::string& path) {
  std::ifstream f(path);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

// The shipped file with `from` replaced by `to`, loaded as "bad.yaml": a ConfigError whose
// message holds each of `expected`.
void ExpectConfigError(const std::string& from, const std::string& to, std::initializer_list<std::string> expected) {
  std::string text = ReadText(stride::testing::SourcePath("config/foothold/foothold.yaml"));
  const size_t at = text.find(from);
  ASSERT_NE(at, std::string::npos) << from;
  text.replace(at, from.size(), to);
  try {
    LoadFootholdConfigString(text, "bad.yaml");
    FAIL() << "expected a ConfigError";
  } catch (const config::ConfigError& e) {
    const std::string what = e.what();
    for (const std::string& part : expected) EXPECT_NE(what.find(part), std::string::npos) << what;
  }
}

TEST(FootholdConfig, MisspelledKeyNamesFileLineAndKey) {
  ExpectConfigError("edge_sigma_m", "edge_sigma_mm", {"bad.yaml:", "edge_sigma_m"});
}

TEST(FootholdConfig, InvalidValueIsAConfigError) {
  ExpectConfigError("polygon_num_edges: 8", "polygon_num_edges: 2", {"polygon_num_edges"});
}

// a held foot needs at least the room of a placed one (placement_clearance_m 0.04)
TEST(FootholdConfig, AHoldMarginBelowThePlacementClearanceIsAConfigError) {
  ExpectConfigError("hold_margin_m: 0.10", "hold_margin_m: 0.03", {"hold_margin_m must be >= placement_clearance_m"});
}

// the hysteresis of Sec 3.3.3's choice is a distance, the latch a swing phase
TEST(FootholdConfig, ANegativeHysteresisOrALatchPhaseOutsideZeroOneIsAConfigError) {
  ExpectConfigError("step_over_hysteresis_m: 0.03", "step_over_hysteresis_m: -0.01",
                    {"bad.yaml:", "step_over_hysteresis_m"});
  ExpectConfigError("step_over_latch_phase: 0.5", "step_over_latch_phase: 1.2", {"bad.yaml:", "step_over_latch_phase"});
  ExpectConfigError("step_over_latch_phase: 0.5", "step_over_latch_phase: -0.1",
                    {"bad.yaml:", "step_over_latch_phase"});
}

// the pace's file keeps the thesis's choice: no hysteresis, no latch
TEST(FootholdConfig, TheNarrowStanceFileHasNeitherHysteresisNorLatch) {
  const FootholdConfig c = LoadFootholdConfigFile(stride::testing::SourcePath("config/foothold/narrow_stance.yaml"));
  EXPECT_EQ(c.step_over_hysteresis_m, 0.0);
  EXPECT_EQ(c.step_over_latch_phase, 1.0);
}

// every field, the newer keys included (FootholdConfig's defaulted operator==)
TEST(FootholdConfig, DefaultsEqualTheShippedFile) {
  EXPECT_TRUE(LoadFootholdConfigFile(stride::testing::SourcePath("config/foothold/foothold.yaml")) == FootholdConfig{});
}

TEST(FootholdConfig, NanEntryNamesKeyAndEntry) {
  ExpectConfigError("[1.0, 1.0]", "[1.0, .nan]", {"entry 1 of 'foothold.corrected_weight' = nan must be >= 0"});
}

}  // namespace
}  // namespace stride::foothold
