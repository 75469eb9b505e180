#include "app/controller_config.h"

#include <gtest/gtest.h>

#include <fstream>

#include "test_support/test_paths.h"
#include "config/strict_yaml.h"

namespace stride::app {
namespace {

std::string WriteVariant(const std::string& from, const std::string& to) {
  std::string text = testing::ReadFile(testing::SourcePath("config/controller/default.yaml"));
  const auto at = text.find(from);
  EXPECT_NE(at, std::string::npos);
  text.replace(at, from.size(), to);
  const std::string path = testing::ScratchDir() + "/controller.yaml";
  std::ofstream(path) << text;
  return path;
}

TEST(ControllerConfig, DefaultConfigLoads) {
  const auto c = LoadControllerConfig(testing::SourcePath("config/controller/default.yaml"));
  EXPECT_DOUBLE_EQ(c.control_rate_hz, 400.0);
  EXPECT_EQ(c.stand.nominal_keyframe, "stand");
  EXPECT_GT(c.stand.kp[1], 0.0);
}

TEST(ControllerConfig, MisspelledKeyIsAnErrorWithLine) {
  const std::string path = WriteVariant("  kd_damping:", "  kd_dampign:");
  try {
    LoadControllerConfig(path);
    FAIL();
  } catch (const config::ConfigError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find(path + ":"), std::string::npos) << what;
    EXPECT_NE(what.find("kd_dampign"), std::string::npos) << what;
  }
}

TEST(ControllerConfig, MissingKeyIsAnError) {
  const std::string path = WriteVariant("control_rate_hz: 400", "");
  try {
    LoadControllerConfig(path);
    FAIL();
  } catch (const config::ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("control_rate_hz"), std::string::npos) << e.what();
  }
}

TEST(ControllerConfig, BadLimitsAreRejected) {
  EXPECT_THROW(LoadControllerConfig(WriteVariant("[-2.6, 2.6]", "[2.6, -2.6]")), config::ConfigError);
}

TEST(ControllerConfig, CommandVelocityLimitsMustBePositive) {
  const auto c = LoadControllerConfig(testing::SourcePath("config/controller/default.yaml"));
  EXPECT_GT(c.locomotion.command_velocity_limits[0], 0.0);
  try {
    LoadControllerConfig(WriteVariant("command_velocity_limits: [0.6, 0.3, 0.6]", "command_velocity_limits: [0.6, 0.0, 0.6]"));
    FAIL();
  } catch (const config::ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("command_velocity_limits"), std::string::npos) << e.what();
  }
  EXPECT_THROW(LoadControllerConfig(WriteVariant("command_velocity_limits: [0.6, 0.3, 0.6]", "command_velocity_limits: [0.6, 0.3]")),
               config::ConfigError);
}

}  // namespace
}  // namespace stride::app
