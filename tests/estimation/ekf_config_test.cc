// config/estimation/ekf.yaml: the shipped file equals the struct's defaults; the loader
// is strict (a misspelled, missing or out-of-range key is an error naming file:line:key).
#include <gtest/gtest.h>

#include <string>

#include "config/strict_yaml.h"
#include "estimation/ekf_config.h"
#include "test_support/test_paths.h"

namespace stride::estimation {
namespace {

std::string Shipped() { return stride::testing::ReadFile(stride::testing::SourcePath("config/estimation/ekf.yaml")); }

std::string ErrorOf(const std::string& text) {
  try {
    LoadEkfConfigString(text, "ekf.yaml");
  } catch (const config::ConfigError& e) {
    return e.what();
  }
  return "";
}

std::string Replace(std::string text, const std::string& from, const std::string& to) {
  const size_t at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  return text.replace(at, from.size(), to);
}

TEST(EkfConfigTest, ShippedFileEqualsDefaults) {
  EXPECT_TRUE(LoadEkfConfigFile(stride::testing::SourcePath("config/estimation/ekf.yaml")) == EkfConfig{});
}

TEST(EkfConfigTest, StrictErrorsNameFileLineAndKey) {
  const std::string typo = ErrorOf(Replace(Shipped(), "gyro_noise_density:", "gyro_noise_densty:"));
  EXPECT_NE(typo.find("ekf.yaml:"), std::string::npos) << typo;
  EXPECT_NE(typo.find("gyro_noise_densty"), std::string::npos) << typo;
  const std::string range = ErrorOf(Replace(Shipped(), "innovation_gate_chi2: 16.27", "innovation_gate_chi2: -1"));
  EXPECT_NE(range.find("ekf.innovation_gate_chi2"), std::string::npos) << range;
  const std::string missing = ErrorOf(Replace(Shipped(), "  max_dt_s: 0.1 ", ""));
  EXPECT_NE(missing.find("max_dt_s"), std::string::npos) << missing;
  EXPECT_EQ(ErrorOf(Shipped()), "");
}

}  // namespace
}  // namespace stride::estimation
