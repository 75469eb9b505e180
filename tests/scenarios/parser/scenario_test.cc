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
  EXPECT_NE(ErrorOf("seed: 1\nduration_s: 5\nscene: {type: flat}\ncriteria: {}\n").find("initial"),
            std::string::npos);
}

}  // namespace
}  // namespace stride::scenario
