// Friction-pyramid geometry (eq 5.3) and the strict WBC config.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <fstream>
#include <iterator>
#include <string>

#include "config/strict_yaml.h"
#include "wbc/friction_pyramid.h"
#include "wbc/wbc_config.h"

namespace stride::wbc {
namespace {

TEST(FrictionPyramid, FrameIsOrthonormalAndFollowsTheHeading) {
  const Eigen::Vector3d n = Eigen::AngleAxisd(0.35, Eigen::Vector3d(1, 2, 0).normalized()) * Eigen::Vector3d::UnitZ();
  const ContactFrame frame = MakeContactFrame(3.0 * n, Eigen::Vector3d(1, 0.2, 0));
  EXPECT_NEAR((frame.n_world - n).norm(), 0.0, 1e-12);
  EXPECT_NEAR(frame.h_world.norm(), 1.0, 1e-12);
  EXPECT_NEAR(frame.h_world.dot(frame.n_world), 0.0, 1e-12);
  EXPECT_NEAR((frame.h_world.cross(frame.l_world) - frame.n_world).norm(), 0.0, 1e-12);
  EXPECT_GT(frame.h_world.dot(Eigen::Vector3d(1, 0.2, 0).normalized()), 0.9);
  // degenerate inputs fall back
  const ContactFrame fallback = MakeContactFrame(Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitZ());
  EXPECT_EQ(fallback.n_world, Eigen::Vector3d::UnitZ());
  EXPECT_NEAR(fallback.h_world.dot(Eigen::Vector3d::UnitX()), 1.0, 1e-12);
}

TEST(FrictionPyramid, RowsSeparateInsideFromOutside) {
  const ContactFrame frame = MakeContactFrame(Eigen::Vector3d(0.2, -0.1, 1.0), Eigen::Vector3d::UnitX());
  const double mu = 0.5;
  const auto rows = FrictionPyramidRows(frame, mu);
  const double fn = 100.0;
  // along each tangent, just inside and just outside mu fn
  for (const Eigen::Vector3d& t :
       {frame.h_world, frame.l_world, Eigen::Vector3d(-frame.h_world), Eigen::Vector3d(-frame.l_world)}) {
    EXPECT_LE((rows * (fn * frame.n_world + 0.99 * mu * fn * t)).maxCoeff(), 0.0);
    EXPECT_GT((rows * (fn * frame.n_world + 1.01 * mu * fn * t)).maxCoeff(), 0.0);
  }
  EXPECT_GT((rows * (-frame.n_world)).maxCoeff(), 0.0);  // pulling is outside
}

TEST(WbcConfig, ShippedFileLoads) {
  const WbcConfig c = LoadWbcConfig(std::string(STRIDE_SOURCE_DIR) + "/config/wbc/wbc.yaml");
  EXPECT_EQ(c.torque_limit, 80.0);
  EXPECT_GT(c.kp_com.minCoeff(), 0.0);
}

std::string ShippedText() {
  std::ifstream file(std::string(STRIDE_SOURCE_DIR) + "/config/wbc/wbc.yaml");
  return std::string(std::istreambuf_iterator<char>(file), {});
}

TEST(WbcConfig, UnknownKeyNamesFileLineAndKey) {
  std::string text = ShippedText();
  text.replace(text.find("  torque_limit:"), 15, "  torque_limti:");
  try {
    ParseWbcConfig(text, "wbc_test.yaml");
    FAIL() << "accepted a misspelt key";
  } catch (const config::ConfigError& e) {
    const std::string message = e.what();
    EXPECT_NE(message.find("wbc_test.yaml:"), std::string::npos) << message;
    EXPECT_NE(message.find("torque_limit"), std::string::npos) << message;
  }
}

TEST(WbcConfig, OutOfRangeValueIsRejected) {
  std::string text = ShippedText();
  text.replace(text.find("min_normal_force: 10.0"), 22, "min_normal_force: -1.0");
  EXPECT_THROW(ParseWbcConfig(text, "wbc_test.yaml"), config::ConfigError);
  WbcConfig c;
  c.weight_swing = 0.0;
  EXPECT_THROW(Validate(c), std::invalid_argument);
}

TEST(WbcConfig, DefaultsEqualTheShippedFile) {
  EXPECT_TRUE(LoadWbcConfig(std::string(STRIDE_SOURCE_DIR) + "/config/wbc/wbc.yaml") == WbcConfig{});
}

TEST(WbcConfig, NanTorqueLimitNamesLineKeyAndRange) {
  try {
    ParseWbcConfig("wbc:\n  torque_limit: .nan\n", "w.yaml");
    FAIL();
  } catch (const config::ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("w.yaml:2:17: 'wbc.torque_limit' = nan must be > 0"), std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace stride::wbc
