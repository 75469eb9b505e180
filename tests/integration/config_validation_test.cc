// Bad input found at load time: stride-controller --check-config and stride run exit 2
// with a located message and write nothing (each case ran, or exited 1, or aborted,
// before the checks).
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include "test_support/scenario_files.h"
#include "test_support/test_paths.h"

namespace stride {
namespace {

namespace fs = std::filesystem;

// Runs `<binary> <args>` with output in <dir>/out.txt; returns the exit code (-1: signal).
int Run(const std::string& dir, const std::string& binary, const std::string& args) {
  const std::string command = testing::BinPath(binary) + " " + args + " > " + dir + "/out.txt 2>&1";
  const int status = std::system(command.c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

std::string ControllerVariant(const std::string& dir, const std::string& from, const std::string& to) {
  std::string text = testing::ReadFile(testing::SourcePath("config/controller/default.yaml"));
  text.replace(text.find(from), from.size(), to);
  const std::string path = dir + "/controller.yaml";
  std::ofstream(path) << text;
  return path;
}

int CheckConfig(const std::string& dir, const std::string& config) {
  return Run(dir, "stride-controller", "--check-config --config " + config + " --root " + testing::SourcePath(""));
}

// a NaN tilt limit turned the tilt check off: a push made the robot fall with no trip
TEST(CheckConfig, NanTiltLimitExitsTwoNamingFileLineAndKey) {
  const std::string dir = testing::ScratchDir();
  EXPECT_EQ(CheckConfig(dir, ControllerVariant(dir, "max_tilt_rad: 0.8", "max_tilt_rad: .nan")), 2);
  const std::string out = testing::ReadFile(dir + "/out.txt");
  EXPECT_NE(out.find("controller.yaml:17:17: 'safety.max_tilt_rad' = nan must be in (0, 1.5708]"), std::string::npos)
      << out;
}

// aborted with SIGABRT (an escaped yaml-cpp exception)
TEST(CheckConfig, NonScalarKeyExitsTwo) {
  const std::string dir = testing::ScratchDir();
  EXPECT_EQ(CheckConfig(dir, ControllerVariant(dir, "safety:\n", "safety:\n  ? [a, b]\n  : 1\n")), 2);
  EXPECT_NE(testing::ReadFile(dir + "/out.txt").find("controller.yaml:17:5"), std::string::npos);
}

TEST(CheckConfig, TorqueLimitBeyondTheDrivesExitsTwo) {
  const std::string dir = testing::ScratchDir();
  EXPECT_EQ(CheckConfig(dir, ControllerVariant(dir, "torque_limit: 80.0", "torque_limit: 200.0")), 2);
  EXPECT_NE(testing::ReadFile(dir + "/out.txt").find("drives' limit 80"), std::string::npos);
}

// `stride run` of trot_forward.yaml with one text replaced: exit 2, a message naming
// `expect`, and no results folder
void ExpectRunRefused(const std::string& from, const std::string& to, const std::string& expect) {
  const std::string dir = testing::ScratchDir();
  const std::string scenario = testing::WriteScenarioVariant(dir, "scenarios/trot_forward.yaml", "bad", {{from, to}});
  EXPECT_EQ(Run(dir, "stride",
                "run " + scenario + " --results " + dir + "/results --run x --source " + testing::SourcePath("")),
            2);
  const std::string out = testing::ReadFile(dir + "/out.txt");
  EXPECT_NE(out.find(expect), std::string::npos) << out;
  EXPECT_FALSE(fs::exists(dir + "/results")) << "nothing is written for bad input";
}

TEST(RunPreflight, UnknownKeyframe) {
  ExpectRunRefused("keyframe: stand", "keyframe: sit", "'initial.keyframe' 'sit' is not a keyframe");
}

TEST(RunPreflight, TimelineVelocityBeyondTheLimits) {
  ExpectRunRefused("velocity: [0.4, 0.0, 0.0]", "velocity: [0.9, 0.0, 0.0]", "vx = 0.9 is beyond +-0.6");
}

TEST(RunPreflight, TimelineGaitNotInTheControllerConfig) {
  ExpectRunRefused("gait: trot", "gait: gallop", "'commands[1].gait' 'gallop' is not in locomotion.gaits");
}

TEST(RunPreflight, DuplicateKey) { ExpectRunRefused("duration_s:", "seed: 2\nduration_s:", "duplicate key 'seed'"); }

TEST(RunPreflight, SimRobotModelThatIsNotAFile) {
  ExpectRunRefused("commands:", "sim: {perturbations: {robot_model: models/anymal/missing.xml}}\ncommands:",
                   "bad.yaml:11:36: 'sim.perturbations.robot_model' models/anymal/missing.xml is not a file");
}

// a simulator robot file without a foot the simulator needs: found before the run folder
TEST(RunPreflight, SimRobotModelWithoutAFoot) {
  const std::string dir = testing::ScratchDir();
  std::string robot = testing::ReadFile(testing::SourcePath("models/anymal/anymal_perturbed.xml"));
  const std::string foot = "<geom name=\"RH_foot\"";
  ASSERT_NE(robot.find(foot), std::string::npos);
  robot.replace(robot.find(foot), foot.size(), "<geom name=\"RH_toe\"");
  std::ofstream(dir + "/robot.xml") << robot;
  const std::string relative = fs::relative(dir + "/robot.xml", testing::SourcePath("")).string();
  const std::string scenario = testing::WriteScenarioVariant(
      dir, "scenarios/trot_forward.yaml", "bad",
      {{"commands:", "sim: {perturbations: {robot_model: " + relative + "}}\ncommands:"}});
  EXPECT_EQ(
      stride::Run(dir, "stride",
                  "run " + scenario + " --results " + dir + "/results --run x --source " + testing::SourcePath("")),
      2);
  const std::string out = testing::ReadFile(dir + "/out.txt");
  EXPECT_NE(out.find("bad.yaml:11:"), std::string::npos) << out;
  EXPECT_NE(out.find("the robot model has no geom 'RH_foot'"), std::string::npos) << out;
  EXPECT_FALSE(fs::exists(dir + "/results")) << "nothing is written for bad input";
}

// a malformed module file (here contact.yaml: `false#` is not a comment) was found only by
// the controller, at t = 0 of a run whose folder was already written
TEST(RunPreflight, ABadModuleConfigFileIsFoundBeforeTheRun) {
  const std::string dir = testing::ScratchDir();
  std::string contact = testing::ReadFile(testing::SourcePath("config/estimation/contact.yaml"));
  const std::string from = "use_contact: true ";
  ASSERT_NE(contact.find(from), std::string::npos);
  contact.replace(contact.find(from), from.size(), "use_contact: true#");
  std::ofstream(dir + "/contact.yaml") << contact;
  const std::string relative = fs::relative(dir, testing::SourcePath("")).string();
  const std::string controller = ControllerVariant(dir, "contact_config: config/estimation/contact.yaml",
                                                   "contact_config: " + relative + "/contact.yaml");
  const std::string scenario =
      testing::WriteScenarioVariant(dir, "scenarios/trot_forward.yaml", "bad",
                                    {{"duration_s:", "controller_config: " + controller + "\nduration_s:"}});
  EXPECT_EQ(
      stride::Run(dir, "stride",
                  "run " + scenario + " --results " + dir + "/results --run x --source " + testing::SourcePath("")),
      2);
  const std::string out = testing::ReadFile(dir + "/out.txt");
  EXPECT_NE(out.find("contact.yaml:14:"), std::string::npos) << out;
  EXPECT_NE(out.find("touchdown.use_contact"), std::string::npos) << out;
  EXPECT_FALSE(fs::exists(dir + "/results")) << "nothing is written for bad input";
}

}  // namespace
}  // namespace stride
