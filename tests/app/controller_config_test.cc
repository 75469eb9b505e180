#include "app/controller_config.h"

#include <gtest/gtest.h>

#include <fstream>

#include "config/strict_yaml.h"
#include "perception/perception_config.h"
#include "test_support/test_paths.h"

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
    LoadControllerConfig(
        WriteVariant("command_velocity_limits: [0.6, 0.3, 0.6]", "command_velocity_limits: [0.6, 0.0, 0.6]"));
    FAIL();
  } catch (const config::ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("command_velocity_limits"), std::string::npos) << e.what();
  }
  EXPECT_THROW(LoadControllerConfig(
                   WriteVariant("command_velocity_limits: [0.6, 0.3, 0.6]", "command_velocity_limits: [0.6, 0.3]")),
               config::ConfigError);
}

std::string ErrorOf(const std::string& from, const std::string& to) {
  try {
    LoadControllerConfig(WriteVariant(from, to));
  } catch (const config::ConfigError& e) {
    return e.what();
  }
  return "";
}

// the shipped file is the truth; the defaults may not drift from it
TEST(ControllerConfig, DefaultsEqualTheShippedFile) {
  EXPECT_TRUE(LoadControllerConfig(testing::SourcePath("config/controller/default.yaml")) == ControllerConfig{});
}

// a NaN tilt limit turned the tilt check off (a push made the robot fall with no trip)
TEST(ControllerConfig, TiltLimitMustBeInZeroToHalfPi) {
  for (const char* bad : {".nan", "-0.1", "0.0", "1.6", ".inf"}) {
    const std::string error = ErrorOf("max_tilt_rad: 0.8", std::string("max_tilt_rad: ") + bad);
    EXPECT_NE(error.find("controller.yaml:17:17: 'safety.max_tilt_rad'"), std::string::npos) << error;
    EXPECT_NE(error.find("must be in (0, 1.5708]"), std::string::npos) << error;
  }
}

TEST(ControllerConfig, PositiveValuesMustBePositive) {
  EXPECT_NE(ErrorOf("torque_limit: 80.0", "torque_limit: -80").find("'safety.torque_limit' = -80 must be > 0"),
            std::string::npos);
  EXPECT_NE(ErrorOf("kd_damping: 2.0", "kd_damping: 0").find("'safety.kd_damping' = 0 must be > 0"), std::string::npos);
  EXPECT_NE(ErrorOf("max_acceleration: 0.5", "max_acceleration: .nan").find("'locomotion.max_acceleration'"),
            std::string::npos);
}

TEST(ControllerConfig, TimeoutsMustBeFiniteAndPositive) {
  EXPECT_NE(ErrorOf("state_timeout_s: 1.0", "state_timeout_s: .nan").find("'hal.state_timeout_s' = nan"),
            std::string::npos);
  EXPECT_NE(ErrorOf("connect_timeout_s: 30.0", "connect_timeout_s: .inf").find("'hal.connect_timeout_s' = inf"),
            std::string::npos);
  EXPECT_NE(ErrorOf("connect_timeout_s: 30.0", "connect_timeout_s: -1").find("must be in (0, 3600]"),
            std::string::npos);
}

TEST(ControllerConfig, JointLimitsMustBeFiniteAndOrdered) {
  EXPECT_NE(ErrorOf("[-2.6, 2.6]", "[-.inf, 2.6]").find("entry 0 of 'safety.hfe_limits' = -inf"), std::string::npos);
  EXPECT_NE(ErrorOf("[-2.6, 2.6]", "[.nan, 2.6]").find("'safety.hfe_limits'"), std::string::npos);
  EXPECT_NE(ErrorOf("[-2.6, 2.6]", "[2.6, -2.6]").find("min < max"), std::string::npos);
}

TEST(ControllerConfig, MarginsAndGainsMustBeNonNegative) {
  EXPECT_NE(ErrorOf("joint_limit_margin: 0.15", "joint_limit_margin: -0.1").find("'safety.joint_limit_margin' = -0.1"),
            std::string::npos);
  EXPECT_NE(
      ErrorOf("kp: [150.0, 150.0, 150.0]", "kp: [150.0, -1.0, 150.0]").find("entry 1 of 'stand.kp' = -1 must be >= 0"),
      std::string::npos);
  EXPECT_NE(ErrorOf("swing_kd: [2.0, 2.0, 2.0]", "swing_kd: [2.0, 2.0, .nan]").find("entry 2 of 'locomotion.swing_kd'"),
            std::string::npos);
}

TEST(ControllerConfig, SafetyLimitsAreCheckedWithFileLineAndKey) {
  EXPECT_NE(ErrorOf("joint_velocity_limits: [15.0, 15.0, 15.0]", "joint_velocity_limits: [15.0, .nan, 15.0]")
                .find("controller.yaml:24:33: entry 1 of 'safety.joint_velocity_limits' = nan"),
            std::string::npos);
  EXPECT_NE(ErrorOf("joint_velocity_margin: 0.0", "joint_velocity_margin: -1").find("'safety.joint_velocity_margin'"),
            std::string::npos);
  EXPECT_NE(ErrorOf("max_kd: 20.0", "max_kd: 0").find("'safety.max_kd' = 0 must be in (0, 1000]"), std::string::npos);
  EXPECT_NE(ErrorOf("imu_quat_norm_tolerance: 0.01", "imu_quat_norm_tolerance: .inf")
                .find("'safety.imu_quat_norm_tolerance' = inf"),
            std::string::npos);
  EXPECT_NE(ErrorOf("max_gyro_rate: 6.0", "max_gyro_rate: 0").find("controller.yaml:31:18: 'safety.max_gyro_rate'"),
            std::string::npos);
  EXPECT_NE(ErrorOf("base_collapse_fraction: 0.6", "base_collapse_fraction: 1.0")
                .find("controller.yaml:33:27: 'safety.base_collapse_fraction' = 1 must be in (0, 1)"),
            std::string::npos);
  EXPECT_NE(ErrorOf("base_collapse_time_s: 0.2", "base_collapse_time_s: .nan").find("'safety.base_collapse_time_s'"),
            std::string::npos);
  EXPECT_NE(ErrorOf("max_plan_age_s: 0.5", "max_plan_age_s: 0").find("controller.yaml:44:19: 'timing.max_plan_age_s'"),
            std::string::npos);
  EXPECT_NE(ErrorOf("max_tilt_rad: 0.35", "max_tilt_rad: 2").find("'recovery.max_tilt_rad' = 2"), std::string::npos);
  EXPECT_NE(ErrorOf("max_joint_velocity: 0.5", "max_joint_velocity: -0.5").find("'recovery.max_joint_velocity'"),
            std::string::npos);
  EXPECT_NE(ErrorOf("feedforward_ramp_s: 0.5", "feedforward_ramp_s: .nan")
                .find("controller.yaml:50:23: 'recovery.feedforward_ramp_s' = nan"),
            std::string::npos);
  EXPECT_NE(ErrorOf("  max_plan_age_s: 0.5", "").find("missing required key 'timing.max_plan_age_s'"),
            std::string::npos);
}

// a configured gain the safety layer would clamp is an error at the gain's line
TEST(ControllerConfig, ConfiguredGainsMustBeWithinTheSafetyMaxima) {
  EXPECT_NE(ErrorOf("max_kp: 400.0", "max_kp: 100.0")
                .find("controller.yaml:12:7: entry 0 of 'stand.kp' = 150 must be <= safety.max_kp = 100"),
            std::string::npos);
  EXPECT_NE(ErrorOf("swing_kd: [2.0, 2.0, 2.0]", "swing_kd: [2.0, 25.0, 2.0]")
                .find("entry 1 of 'locomotion.swing_kd' = 25 must be <= safety.max_kd = 20"),
            std::string::npos);
}

TEST(ControllerConfig, CountsMustBeInRange) {
  EXPECT_NE(ErrorOf("replan_every_n_ticks: 20", "replan_every_n_ticks: 0").find("must be in [1, 10000]"),
            std::string::npos);
  EXPECT_NE(ErrorOf("control_rate_hz: 400", "control_rate_hz: .nan").find("'control_rate_hz' = nan"),
            std::string::npos);
}

TEST(ControllerConfig, DuplicateKeyIsAnError) {
  EXPECT_NE(ErrorOf("  kd_damping: 2.0", "  kd_damping: 2.0\n  kd_damping: 0.0").find("duplicate key 'kd_damping'"),
            std::string::npos);
}

TEST(ControllerConfig, TorqueLimitWithinTheDrivesAndKnownKeyframe) {
  const std::string path = testing::SourcePath("config/controller/default.yaml");
  ControllerConfig c = LoadControllerConfig(path);
  EXPECT_NO_THROW(CheckAgainstModel(path, c, 80.0, {"crouch", "stand"}));
  c.safety.torque_limit = 81.0;
  try {
    CheckAgainstModel(path, c, 80.0, {"crouch", "stand"});
    FAIL();
  } catch (const config::ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find(
                  "default.yaml:18:17: 'safety.torque_limit' = 81 N m must be <= the drives' limit 80"),
              std::string::npos)
        << e.what();
  }
  c = LoadControllerConfig(path);
  c.stand.nominal_keyframe = "sit";
  EXPECT_THROW(CheckAgainstModel(path, c, 80.0, {"crouch", "stand"}), config::ConfigError);
}

}  // namespace
}  // namespace stride::app

namespace stride::app {
namespace {

// the default runs the EKF; config/controller/ground_truth.yaml is default.yaml on the
// simulator's truth: nothing else may differ
TEST(ControllerConfig, GroundTruthVariantIsTheDefaultWithTheTruthAsEstimator) {
  EXPECT_EQ(LoadControllerConfig(testing::SourcePath("config/controller/default.yaml")).estimation.estimator, "ekf");
  ControllerConfig truth = LoadControllerConfig(testing::SourcePath("config/controller/ground_truth.yaml"));
  EXPECT_EQ(truth.estimation.estimator, "ground_truth");
  truth.estimation.estimator = ControllerConfig{}.estimation.estimator;
  EXPECT_TRUE(truth == LoadControllerConfig(testing::SourcePath("config/controller/default.yaml")));
}

// the drift-correction ablation differs from default.yaml in the perception file only, and that
// file from perception.yaml in map_drift_correction.enabled only
TEST(ControllerConfig, DriftUncorrectedVariantOnlySwitchesTheCorrectionOff) {
  ControllerConfig off = LoadControllerConfig(testing::SourcePath("config/controller/ekf_drift_uncorrected.yaml"));
  perception::PerceptionConfig p = perception::LoadPerceptionConfigFile(testing::SourcePath(off.perception.config));
  EXPECT_FALSE(p.map_drift_correction.enabled);
  p.map_drift_correction.enabled = true;
  const perception::PerceptionConfig on =
      perception::LoadPerceptionConfigFile(testing::SourcePath("config/perception/perception.yaml"));
  EXPECT_TRUE(p.elevation_map == on.elevation_map);
  EXPECT_TRUE(p.map_processing == on.map_processing);
  EXPECT_TRUE(p.map_drift_correction == on.map_drift_correction);
  off.perception.config = ControllerConfig{}.perception.config;
  EXPECT_TRUE(off == LoadControllerConfig(testing::SourcePath("config/controller/default.yaml")));
}

}  // namespace
}  // namespace stride::app
