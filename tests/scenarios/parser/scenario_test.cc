// The scenario reader: every shipped scenario loads, defaults are the documented ones,
// and bad input is an error naming file:line and the key.
#include "scenarios/parser/scenario.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "test_support/test_paths.h"

namespace stride::scenario {
namespace {

constexpr const char* kMinimal =
    "seed: 3\n"
    "duration_s: 5\n"
    "scene: {type: flat}\n"
    "initial: {keyframe: stand}\n"
    "criteria: {}\n";

std::string Write(const std::string& text) {
  const std::string path = testing::ScratchDir() + "/case.yaml";
  std::ofstream(path) << text;
  return path;
}

std::string ErrorOf(const std::string& text) {
  try {
    LoadScenario(Write(text));
  } catch (const config::ConfigError& e) {
    return e.what();
  }
  return "";
}

TEST(Scenario, EveryShippedScenarioLoads) {
  int loaded = 0;
  for (const auto& entry : std::filesystem::directory_iterator(testing::SourcePath("scenarios"))) {
    if (entry.path().extension() != ".yaml") continue;
    const Scenario s = LoadScenario(entry.path().string());
    EXPECT_EQ(s.name, entry.path().stem().string());
    EXPECT_GT(s.duration_s, 0.0);
    ++loaded;
  }
  EXPECT_GE(loaded, 15);
}

TEST(Scenario, MinimalFileGetsTheDocumentedDefaults) {
  const Scenario s = LoadScenario(Write(kMinimal));
  EXPECT_EQ(s.name, "case");
  EXPECT_EQ(s.seed, 3u);
  EXPECT_EQ(s.duration_s, 5.0);
  EXPECT_EQ(s.initial.keyframe, "stand");
  EXPECT_EQ(s.sim.mode, hal::SyncMode::kLockstep);
  EXPECT_EQ(s.sim.control_period_s, 0.0025);
  EXPECT_EQ(s.sim.physics_substeps, 4);
  EXPECT_EQ(s.controller_config, "config/controller/default.yaml");
  EXPECT_TRUE(s.commands.empty());
  EXPECT_TRUE(s.pushes.empty());
  EXPECT_FALSE(s.depth_camera.has_value());
  EXPECT_FALSE(s.faults.kill_controller_at_s.has_value());
  EXPECT_TRUE(s.criteria.no_body_contact);
  EXPECT_EQ(s.video.view, VideoView::kFollow);
  EXPECT_FALSE(s.video.distance_m.has_value());
}

TEST(Scenario, VideoViewIsRead) {
  for (const auto view : {VideoView::kFollow, VideoView::kSide, VideoView::kTop}) {
    const Scenario s =
        LoadScenario(Write(std::string(kMinimal) + "video: {view: " + ToString(view) + ", distance_m: 4.5}\n"));
    EXPECT_EQ(s.video.view, view);
    EXPECT_EQ(s.video.distance_m, 4.5);
  }
  const std::string unknown = ErrorOf(std::string(kMinimal) + "video:\n  fps: 25\n  view: front\n");
  EXPECT_NE(unknown.find("case.yaml:8:"), std::string::npos) << unknown;
  EXPECT_NE(unknown.find("'video.view' must be follow, side or top, not 'front'"), std::string::npos) << unknown;
  EXPECT_NE(ErrorOf(std::string(kMinimal) + "video: {veiw: top}\n").find("veiw"), std::string::npos);
  EXPECT_NE(ErrorOf(std::string(kMinimal) + "video: {distance_m: 0.1}\n")
                .find("'video.distance_m' = 0.1 must be in (0.5, 20]"),
            std::string::npos);
}

TEST(Scenario, SectionsAreReadIntoTheirTypes) {
  const Scenario s = LoadScenario(Write(std::string(kMinimal) +
                                        "sim: {mode: realtime}\n"
                                        "depth_camera: {model: sgbm, width: 320, height: 240}\n"
                                        "commands:\n"
                                        "  - {t: 0, behavior: stand}\n"
                                        "  - {t: 2, behavior: walk, gait: static_walk, velocity: [0.1, 0, 0]}\n"
                                        "pushes: [{start_s: 1, duration_s: 0.2, force: [0, 80, 0]}]\n"));
  EXPECT_EQ(s.sim.mode, hal::SyncMode::kRealtime);
  ASSERT_TRUE(s.depth_camera.has_value());
  EXPECT_EQ(s.depth_camera->model, hal::DepthModel::kSgbm);
  EXPECT_EQ(s.depth_camera->width, 320);
  ASSERT_EQ(s.commands.size(), 2u);
  EXPECT_EQ(s.commands[1].behavior, command::Behavior::kWalk);
  EXPECT_EQ(s.commands[1].gait, "static_walk");
  ASSERT_EQ(s.pushes.size(), 1u);
  EXPECT_EQ(s.pushes[0].force[1], 80.0);
}

TEST(Scenario, ErrorsNameTheFileLineAndKey) {
  const std::string typo = ErrorOf(std::string(kMinimal) + "duraton_s: 4\n");
  EXPECT_NE(typo.find("case.yaml:6"), std::string::npos) << typo;
  EXPECT_NE(typo.find("duraton_s"), std::string::npos) << typo;
  EXPECT_NE(ErrorOf(std::string(kMinimal) + "sim: {mode: fast}\n").find("'sim.mode' must be lockstep or realtime"),
            std::string::npos);
  EXPECT_NE(ErrorOf(std::string(kMinimal) + "depth_camera: {model: lidar}\n").find("depth_camera.model"),
            std::string::npos);
  EXPECT_NE(ErrorOf(std::string(kMinimal) + "commands: [{t: 1, behavior: stand}, {t: 0, behavior: stand}]\n")
                .find("goes back in time"),
            std::string::npos);
  EXPECT_NE(ErrorOf(std::string(kMinimal) + "sim: {control_period_s: -1}\n").find("control_period_s"),
            std::string::npos);
  EXPECT_NE(ErrorOf("seed: 1\nduration_s: 5\nscene: {type: flat}\ncriteria: {}\n").find("initial"), std::string::npos);
}

// each of these ran (or hung, or failed after the results folder was written)
TEST(Scenario, EveryNumberIsRangeChecked) {
  const std::string base = kMinimal;
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"sim: {control_period_s: .nan}\n", "'sim.control_period_s' = nan must be in (0, 0.1]"},
      {"sim: {control_period_s: .inf}\n", "'sim.control_period_s' = inf"},
      {"sim: {physics_substeps: 2147483647}\n", "'sim.physics_substeps' = 2147483647 must be in [1, 100]"},
      {"sim: {drive: {torque_limit: -80}}\n", "'sim.drive.torque_limit' = -80"},
      {"sim: {drive: {speed_limit: .nan}}\n", "'sim.drive.speed_limit' = nan"},
      {"sim: {drive: {kd_damping: 0}}\n", "'sim.drive.kd_damping' = 0"},
      {"sim: {controller_timeout_s: .nan}\n", "'sim.controller_timeout_s' = nan"},
      {"pushes: [{start_s: .nan, duration_s: 0.2, force: [0, 100, 0]}]\n", "'pushes[0].start_s' = nan"},
      {"pushes: [{start_s: 1, duration_s: 0.2, force: [0, .nan, 0]}]\n", "entry 1 of 'pushes[0].force' = nan"},
      {"faults: {kill_controller_at_s: .nan}\n", "'faults.kill_controller_at_s' = nan"},
      {"video: {width: 10000}\n", "'video.width' = 10000 must be in [16, 640]"},
      {"video: {width: 641, height: 480}\n", "must be in [16, 640]"},
      {"video: {width: 321}\n", "must be even"},
      {"depth_camera: {model: stereo_noise, sigma_disparity_px: -1}\n", "'depth_camera.sigma_disparity_px' = -1"},
      {"depth_camera: {model: stereo_noise, random_dropout_probability: 1.5}\n",
       "'depth_camera.random_dropout_probability' = 1.5 must be in [0, 1)"},
      {"depth_camera: {model: ideal, rate_hz: 20, latency_s: 0.05}\n",
       "'depth_camera.latency_s' = 0.05 must be in [0, 0.05)"},
      {"depth_camera: {model: ideal, latency_s: -0.01}\n", "'depth_camera.latency_s' = -0.01"},
  };
  for (const auto& [extra, expect] : cases) {
    const std::string error = ErrorOf(base + extra);
    EXPECT_NE(error.find("case.yaml:"), std::string::npos) << extra << error;
    EXPECT_NE(error.find(expect), std::string::npos) << extra << error;
  }
}

TEST(Scenario, StartPoseAndSceneNumbersAreChecked) {
  EXPECT_NE(ErrorOf("seed: 3\nduration_s: 5\nscene: {type: flat}\ninitial: {keyframe: stand, position: [.nan, 0]}\n"
                    "criteria: {}\n")
                .find("entry 0 of 'initial.position' = nan"),
            std::string::npos);
  EXPECT_NE(ErrorOf("seed: 3\nduration_s: 5\nscene: {type: flat}\ninitial: {keyframe: stand, yaw_deg: .inf}\n"
                    "criteria: {}\n")
                .find("'initial.yaw_deg' = inf"),
            std::string::npos);
  // a NaN step height gave a MuJoCo warning and the run passed
  EXPECT_NE(ErrorOf("seed: 3\nduration_s: 5\nscene: {type: step, step: {height: .nan, distance: 1, width: 2}}\n"
                    "initial: {keyframe: stand}\ncriteria: {}\n")
                .find("'scene.step.height' = nan must be in (0, 2]"),
            std::string::npos);
}

TEST(Scenario, ReachGoalIsRead) {
  const Scenario s =
      LoadScenario(Write("seed: 3\nduration_s: 30\nscene: {type: flat}\ninitial: {keyframe: stand}\n"
                         "criteria:\n  reach: {x_min: 2.6, by_s: 30}\n"));
  ASSERT_TRUE(s.criteria.reach.has_value());
  const auto& r = *s.criteria.reach;
  EXPECT_EQ(r.x_min, 2.6);
  EXPECT_FALSE(r.x_max.has_value());
  EXPECT_FALSE(r.y_min.has_value());
  EXPECT_EQ(r.by_s, 30.0);
  EXPECT_TRUE(r.Contains(2.6, -50.0));
  EXPECT_FALSE(r.Contains(2.59, 0.0));
  const Scenario box =
      LoadScenario(Write("seed: 3\nduration_s: 30\nscene: {type: flat}\ninitial: {keyframe: stand}\n"
                         "criteria:\n  reach: {x_min: 1, x_max: 2, y_min: -0.5, y_max: 0.5, by_s: 12.5}\n"));
  const auto& b = *box.criteria.reach;
  EXPECT_TRUE(b.Contains(1.5, 0.0));
  EXPECT_FALSE(b.Contains(2.1, 0.0));
  EXPECT_FALSE(b.Contains(1.5, 0.6));
  EXPECT_FALSE(b.Contains(1.5, -0.6));
  EXPECT_FALSE(LoadScenario(Write(kMinimal)).criteria.reach.has_value());
}

TEST(Scenario, ReachGoalIsCheckedStrictly) {
  const std::string head = "seed: 3\nduration_s: 30\nscene: {type: flat}\ninitial: {keyframe: stand}\ncriteria:\n";
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"  reach: {x_min: 2.6}\n", "case.yaml:6:10: missing required key 'criteria.reach.by_s'"},
      {"  reach: {by_s: 10}\n", "case.yaml:6:10: 'criteria.reach' needs at least one of x_min, x_max, y_min, y_max"},
      {"  reach: {x_min: 2.6, by_s: 31}\n", "case.yaml:6:29: 'criteria.reach.by_s' = 31 must be in (0, 30]"},
      {"  reach: {x_min: 2.6, by_s: 0}\n", "'criteria.reach.by_s' = 0 must be in (0, 30]"},
      {"  reach: {x_min: .nan, by_s: 10}\n", "case.yaml:6:18: 'criteria.reach.x_min' = nan"},
      {"  reach: {x_min: 2, x_max: 1, by_s: 10}\n",
       "case.yaml:6:28: 'criteria.reach.x_max' must be greater than x_min"},
      {"  reach: {y_min: 1, y_max: 1, by_s: 10}\n", "'criteria.reach.y_max' must be greater than y_min"},
      {"  reach: {x_min: 2.6, by_s: 10, x_mni: 3}\n", "case.yaml:6:33: unknown key 'x_mni'"},
      {"  reach: 2.6\n", "criteria.reach"},
  };
  for (const auto& [extra, expect] : cases) {
    const std::string error = ErrorOf(head + extra);
    EXPECT_NE(error.find(expect), std::string::npos) << extra << error;
  }
}

TEST(Scenario, EstimatorCriteriaAreReadAndCheckedStrictly) {
  const std::string head = "seed: 3\nduration_s: 30\nscene: {type: flat}\ninitial: {keyframe: stand}\ncriteria:\n";
  const Scenario s = LoadScenario(
      Write(head + "  estimator: {velocity_rms_max: 0.05, roll_pitch_rms_max_deg: 1, drift_max_fraction: 0.05}\n"));
  ASSERT_TRUE(s.criteria.estimator.has_value());
  EXPECT_EQ(s.criteria.estimator->velocity_rms_max, 0.05);
  EXPECT_EQ(s.criteria.estimator->roll_pitch_rms_max_deg, 1.0);
  EXPECT_EQ(s.criteria.estimator->drift_max_fraction, 0.05);
  EXPECT_FALSE(s.criteria.estimator->vertical_drift_max_fraction.has_value());
  EXPECT_FALSE(s.criteria.estimator->yaw_drift_max_deg_per_m.has_value());
  EXPECT_FALSE(LoadScenario(Write(kMinimal)).criteria.estimator.has_value());
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"  estimator: {}\n", "case.yaml:6:14: 'criteria.estimator' needs at least one of velocity_rms_max"},
      {"  estimator: {velocity_rms_max: 0}\n", "'criteria.estimator.velocity_rms_max' = 0 must be in (0, 10]"},
      {"  estimator: {drift_max_fraction: .nan}\n", "'criteria.estimator.drift_max_fraction' = nan"},
      {"  estimator: {yaw_drift_max_deg_per_m: -1}\n", "'criteria.estimator.yaw_drift_max_deg_per_m' = -1"},
      {"  estimator: {velocity_rms_max: 0.05, velocity_rms: 0.1}\n", "case.yaml:6:39: unknown key 'velocity_rms'"},
      {"  estimator: 0.05\n", "criteria.estimator"},
  };
  for (const auto& [extra, expect] : cases) {
    const std::string error = ErrorOf(head + extra);
    EXPECT_NE(error.find(expect), std::string::npos) << extra << error;
  }
}

TEST(Scenario, DownStepsAndStairsAreRead) {
  const Scenario s = LoadScenario(testing::SourcePath("scenarios/trot_step_down.yaml"));
  EXPECT_EQ(s.scene.type, scenes::TerrainType::kStep);
  EXPECT_EQ(s.scene.step.direction, scenes::Direction::kDown);
  const Scenario stairs = LoadScenario(testing::SourcePath("scenarios/static_walk_stairs_down.yaml"));
  EXPECT_EQ(stairs.scene.type, scenes::TerrainType::kStairs);
  EXPECT_EQ(stairs.scene.stairs.direction, scenes::Direction::kDown);
  EXPECT_NE(ErrorOf("seed: 3\nduration_s: 5\nscene: {type: step, step: {height: 0.1, distance: 1, width: 2, "
                    "direction: sideways}}\ninitial: {keyframe: stand}\ncriteria: {}\n")
                .find("'scene.step.direction' must be up or down, not 'sideways'"),
            std::string::npos);
}

TEST(Scenario, DuplicateKeysAndSecondDocumentsAreErrors) {
  EXPECT_NE(ErrorOf(std::string(kMinimal) + "seed: 4\n").find("duplicate key 'seed' (first given at line 1)"),
            std::string::npos);
  EXPECT_NE(ErrorOf(std::string(kMinimal) + "---\nseed: 4\n").find("second YAML document"), std::string::npos);
  EXPECT_NE(ErrorOf(std::string(kMinimal) + "? [a, b]\n: 1\n").find("case.yaml:6:3"), std::string::npos);
}

}  // namespace
}  // namespace stride::scenario

namespace stride::scenario {
namespace {

TEST(ScenarioSensors, AbsentOrIdealMeansExactValues) {
  EXPECT_EQ(LoadScenario(Write(kMinimal)).sim.sensors.model, SensorModel::kIdeal);
  EXPECT_EQ(LoadScenario(Write(std::string(kMinimal) + "sim: {sensors: {model: ideal}}\n")).sim.sensors.model,
            SensorModel::kIdeal);
}

TEST(ScenarioSensors, RealisticTakesTheDefaultsAndOverrides) {
  const Scenario s = LoadScenario(Write(std::string(kMinimal) +
                                        "sim:\n"
                                        "  sensors:\n"
                                        "    model: realistic\n"
                                        "    imu: {gyro_noise_density: 2.0e-4, attitude: none, latency_s: 0.001}\n"
                                        "    encoders: {bits: 17}\n"
                                        "    torque: {bandwidth_hz: 100}\n"
                                        "    joint_latency_s: 0.0005\n"));
  const SensorOptions& o = s.sim.sensors;
  EXPECT_EQ(o.model, SensorModel::kRealistic);
  EXPECT_EQ(o.imu.gyro_noise_density, 2.0e-4);
  EXPECT_EQ(o.imu.accel_noise_density, ImuSensorOptions{}.accel_noise_density);
  EXPECT_EQ(o.imu.attitude, AttitudeOutput::kNone);
  EXPECT_EQ(o.imu.latency_s, 0.001);
  EXPECT_EQ(o.encoders.bits, 17);
  EXPECT_EQ(o.encoders.position_noise_rad, EncoderOptions{}.position_noise_rad);
  EXPECT_EQ(o.torque.bandwidth_hz, 100.0);
  EXPECT_EQ(o.joint_latency_s, 0.0005);
}

TEST(ScenarioSensors, MistakesAreErrorsNamingTheKey) {
  const std::string base = kMinimal;
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"sim: {sensors: {}}\n", "missing required key 'sim.sensors.model'"},
      {"sim: {sensors: {model: perfect}}\n", "'sim.sensors.model' must be ideal or realistic, not 'perfect'"},
      {"sim: {sensors: {model: ideal, imu: {latency_s: 0.002}}}\n",
       "'sim.sensors.imu' has no effect with 'model: ideal'"},
      {"sim: {sensors: {model: realistic, imu: {gyro_noise: 1}}}\n", "gyro_noise"},
      {"sim: {sensors: {model: realistic, imu: {attitude: magnetic}}}\n",
       "'sim.sensors.imu.attitude' must be filtered or none"},
      {"sim: {sensors: {model: realistic, imu: {accel_noise_density: -1}}}\n",
       "'sim.sensors.imu.accel_noise_density' = -1"},
      {"sim: {sensors: {model: realistic, encoders: {bits: 64}}}\n",
       "'sim.sensors.encoders.bits' = 64 must be in [8, 32]"},
      {"sim: {sensors: {model: realistic, torque: {bandwidth_hz: 0}}}\n", "'sim.sensors.torque.bandwidth_hz' = 0"},
      {"sim: {sensors: {model: realistic, joint_latency_s: .nan}}\n", "'sim.sensors.joint_latency_s' = nan"},
  };
  for (const auto& [extra, expect] : cases) {
    const std::string error = ErrorOf(base + extra);
    EXPECT_NE(error.find("case.yaml:"), std::string::npos) << extra << error;
    EXPECT_NE(error.find(expect), std::string::npos) << extra << error;
  }
}

TEST(ScenarioPerturbations, AbsentMeansNone) {
  const PerturbationOptions p = LoadScenario(Write(kMinimal)).sim.perturbations;
  EXPECT_FALSE(p.any());
  EXPECT_EQ(SimRobotModel(LoadScenario(Write(kMinimal))), "models/anymal/anymal.xml");
}

TEST(ScenarioPerturbations, EveryOptionIsRead) {
  const Scenario s =
      LoadScenario(Write(std::string(kMinimal) + "sim:\n"
                                                 "  perturbations:\n"
                                                 "    base_mass_scale: 1.1\n"
                                                 "    base_com_offset_m: [0.02, -0.01, 0.0]\n"
                                                 "    payload: {mass_kg: 5, position_m: [0.1, 0, 0.12]}\n"
                                                 "    friction_scale: 0.5\n"
                                                 "    torque_limit_scale: 0.8\n"
                                                 "    command_latency_ticks: 2\n"
                                                 "    joint_damping: 2.5\n"
                                                 "    joint_frictionloss: 0.3\n"
                                                 "    robot_model: models/anymal/anymal_perturbed.xml\n"));
  const PerturbationOptions& p = s.sim.perturbations;
  EXPECT_TRUE(p.any());
  EXPECT_EQ(p.base_mass_scale, 1.1);
  EXPECT_EQ(p.base_com_offset_m, (std::array<double, 3>{0.02, -0.01, 0.0}));
  ASSERT_TRUE(p.payload.has_value());
  EXPECT_EQ(p.payload->mass_kg, 5.0);
  EXPECT_EQ(p.payload->p_base, (std::array<double, 3>{0.1, 0.0, 0.12}));
  EXPECT_EQ(p.friction_scale, 0.5);
  EXPECT_EQ(p.torque_limit_scale, 0.8);
  EXPECT_EQ(p.command_latency_ticks, 2);
  EXPECT_EQ(p.joint_damping, 2.5);
  EXPECT_EQ(p.joint_frictionloss, 0.3);
  EXPECT_EQ(SimRobotModel(s), "models/anymal/anymal_perturbed.xml");
}

TEST(ScenarioPerturbations, MistakesAreErrorsNamingTheLineAndKey) {
  const std::string base = std::string(kMinimal) + "sim:\n  perturbations:\n";
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"    base_mass_scale: 3\n", "case.yaml:8:22: 'sim.perturbations.base_mass_scale' = 3 must be in [0.5, 2]"},
      {"    base_mass_scale: .nan\n", "'sim.perturbations.base_mass_scale' = nan"},
      {"    base_com_offset_m: [0.2, 0, 0]\n", "'sim.perturbations.base_com_offset_m'"},
      {"    base_com_offset_m: [0, 0]\n", "base_com_offset_m"},
      {"    payload: {mass_kg: 0, position_m: [0, 0, 0]}\n", "'sim.perturbations.payload.mass_kg' = 0"},
      {"    payload: {mass_kg: 5}\n", "missing required key 'sim.perturbations.payload.position_m'"},
      {"    friction_scale: 0\n", "'sim.perturbations.friction_scale' = 0 must be in [0.1, 2]"},
      {"    torque_limit_scale: -1\n", "'sim.perturbations.torque_limit_scale' = -1"},
      {"    command_latency_ticks: 3\n", "'sim.perturbations.command_latency_ticks' = 3 must be in [0, 2]"},
      {"    command_latency_ticks: 1.5\n", "command_latency_ticks"},
      {"    joint_damping: -0.1\n", "'sim.perturbations.joint_damping' = -0.1"},
      {"    joint_frictionloss: .inf\n", "'sim.perturbations.joint_frictionloss' = inf"},
      {"    robot_model: /etc/passwd\n", "'sim.perturbations.robot_model' must be a path inside the repository"},
      {"    robot_model: ../x.xml\n", "'sim.perturbations.robot_model' must be a path inside the repository"},
      {"    mass_scale: 1.1\n", "mass_scale"},
  };
  for (const auto& [extra, expect] : cases) {
    const std::string error = ErrorOf(base + extra);
    EXPECT_NE(error.find("case.yaml:"), std::string::npos) << extra << error;
    EXPECT_NE(error.find(expect), std::string::npos) << extra << error;
  }
}

TEST(ScenarioPerturbations, EveryRobustnessScenarioLoads) {
  int loaded = 0;
  for (const auto& entry : std::filesystem::directory_iterator(testing::SourcePath("scenarios/robustness"))) {
    if (entry.path().extension() != ".yaml" || entry.path().stem() == "batch") continue;
    const Scenario s = LoadScenario(entry.path().string());
    EXPECT_TRUE(s.sim.perturbations.any()) << s.name;
    EXPECT_FALSE(s.pushes.empty()) << s.name;
    ++loaded;
  }
  EXPECT_GE(loaded, 8);
}

}  // namespace
}  // namespace stride::scenario
