// End-to-end: stride runs stride-sim and stride-controller as separate processes
// over the shared-memory HAL. Lock-step, headless.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "common/json_file.h"
#include "test_support/scenario_files.h"
#include "test_support/test_paths.h"
#include "tools/runner/metrics.h"
#include "tools/runner/scenario_runner.h"

namespace stride::runner {
namespace {

namespace fs = std::filesystem;

RunOptions Options(const std::string& results) { return testing::BuildRunOptions(results); }

// stand.yaml with extra top-level YAML appended (and its name kept as `name`)
std::string StandVariant(const std::string& dir, const std::string& name, const std::string& extra,
                         double duration_s = 10.0) {
  return testing::WriteScenarioVariant(dir, "scenarios/stand.yaml", name,
                                       {{"duration_s: 10.0", "duration_s: " + std::to_string(duration_s)}}, extra);
}

TEST(Scenario, StandPasses) {
  const std::string results = testing::ScratchDir();
  const auto sc = scenario::LoadScenario(testing::SourcePath("scenarios/stand.yaml"));
  const auto outcome = RunScenario(sc, Options(results));
  const auto m = ComputeMetrics(sc, outcome);
  for (const auto& c : m.checks) EXPECT_TRUE(c.passed) << c.name << " = " << c.value << " (limit " << c.limit << ")";
  EXPECT_TRUE(m.passed) << outcome.problem;
  // the numbers: within 2 cm of 0.559 m after 3 s, tilt below 2 deg, 10 s
  EXPECT_NEAR(m.mean_base_height_settled, 0.559, 0.02);
  EXPECT_LT(m.max_height_error_settled, 0.02);
  EXPECT_LT(m.max_tilt_deg_settled, 2.0);
  EXPECT_GE(m.simulated_s, 10.0 - 1e-9);
  EXPECT_TRUE(fs::exists(outcome.run_dir + "/sim_log.csv"));
  EXPECT_TRUE(fs::exists(outcome.run_dir + "/scene.xml"));
}

TEST(Scenario, LockstepRunsAreBitIdentical) {
  const std::string dir = testing::ScratchDir();
  const auto sc = scenario::LoadScenario(testing::SourcePath("scenarios/stand.yaml"));
  testing::ExpectBitIdenticalRuns(sc, dir + "/results");
}

TEST(Scenario, KilledControllerMakesDrivesDampWithin20msOfSimTime) {
  const std::string dir = testing::ScratchDir();
  const std::string path = StandVariant(dir, "kill_controller",
                                        "faults:\n  kill_controller_at_s: 1.0\n"
                                        "sim:\n  controller_timeout_s: 0.5\n  after_controller_loss_s: 0.2\n");
  const auto sc = scenario::LoadScenario(path);
  const auto outcome = RunScenario(sc, Options(dir + "/results"));
  EXPECT_EQ(outcome.controller.signal, SIGKILL);
  EXPECT_EQ(outcome.sim.exit_code, 3) << "the sim reports the lost controller";
  nlohmann::json summary = common::ReadJsonFile(outcome.run_dir + "/sim_summary.json");
  EXPECT_EQ(summary["status"].get<std::string>(), "controller_lost");
  const double last_command = summary["last_command_s"].get<double>();
  const double damping = summary["first_watchdog_damping_s"].get<double>();
  ASSERT_GT(last_command, 0.0);
  ASSERT_GT(damping, last_command);
  EXPECT_LE(damping - last_command, 0.020);
  // and the log shows all twelve drives damping from then on until the end
  const Series log = ReadCsv(outcome.run_dir + "/sim_log.csv");
  const int t = log.Column("t"), w = log.Column("watchdog_joints");
  int damped_rows = 0;
  for (const auto& r : log.rows) {
    if (r[t] > last_command + 0.020) {
      EXPECT_EQ(r[w], 12) << "t = " << r[t];
      ++damped_rows;
    }
  }
  EXPECT_GT(damped_rows, 40);
  const auto m = ComputeMetrics(sc, outcome);
  EXPECT_FALSE(m.passed);
}

TEST(Scenario, KilledSimMakesControllerLatchSafeModeAndExitNonZero) {
  const std::string dir = testing::ScratchDir();
  const std::string path = StandVariant(dir, "kill_sim", "faults:\n  kill_sim_at_s: 1.0\n");
  const auto sc = scenario::LoadScenario(path);
  const auto outcome = RunScenario(sc, Options(dir + "/results"));
  EXPECT_EQ(outcome.sim.signal, SIGKILL);
  EXPECT_EQ(outcome.controller.exit_code, 3);
  const std::string log = testing::ReadFile(outcome.run_dir + "/controller.log");
  EXPECT_NE(log.find("no robot state"), std::string::npos) << log;
  EXPECT_NE(log.find("latched safe damping mode"), std::string::npos) << log;
  nlohmann::json summary = common::ReadJsonFile(outcome.run_dir + "/controller_summary.json");
  EXPECT_TRUE(summary["safety_latched"].get<bool>());
  EXPECT_EQ(summary["safety_reason"].get<std::string>(), "stale_state");
  EXPECT_FALSE(ComputeMetrics(sc, outcome).passed);
}

TEST(Scenario, RealtimeModeStandsWallClockPaced) {
  const std::string dir = testing::ScratchDir();
  const std::string path = StandVariant(dir, "stand_realtime", "sim:\n  mode: realtime\n", 4.0);
  std::string text = testing::ReadFile(path);
  text.replace(text.find("settle_time_s: 3.0"), 18, "settle_time_s: 3.5");
  std::ofstream(path) << text;
  const auto sc = scenario::LoadScenario(path);
  const auto outcome = RunScenario(sc, Options(dir + "/results"));
  const auto m = ComputeMetrics(sc, outcome);
  for (const auto& c : m.checks) EXPECT_TRUE(c.passed) << c.name << " = " << c.value;
  nlohmann::json summary = common::ReadJsonFile(outcome.run_dir + "/sim_summary.json");
  // paced by the wall clock (absolute sleeps): never faster than real time; how many
  // periods the controller answered in time depends on the machine's load, so only
  // that it answered is checked (no wall-clock deadline in a test)
  EXPECT_GE(summary["wall_time_s"].get<double>(), 4.0 * 0.98);
  EXPECT_LT(summary["wall_time_s"].get<double>(), 4.0 * 3.0);
  EXPECT_GT(summary["commands"].get<double>(), 100);
}

TEST(Scenario, HangIsDetectedAndBothProcessesAreStopped) {
  const std::string dir = testing::ScratchDir();
  // a 60 s real-time run cannot finish within a 3 s hang limit
  const std::string path = StandVariant(dir, "stand_hang", "sim:\n  mode: realtime\n", 60.0);
  const auto sc = scenario::LoadScenario(path);
  auto o = Options(dir + "/results");
  o.hang_timeout_s = 3.0;
  const auto outcome = RunScenario(sc, o);
  EXPECT_TRUE(outcome.hang);
  EXPECT_TRUE(outcome.sim.killed_by_runner);
  EXPECT_TRUE(outcome.controller.killed_by_runner);
  EXPECT_NE(outcome.problem.find("hang"), std::string::npos) << outcome.problem;
  EXPECT_LT(outcome.wall_time_s, 20.0);
  EXPECT_FALSE(ComputeMetrics(sc, outcome).passed);
}

// runs the stride CLI; returns its exit code and fills `output`
int RunStride(const std::string& args, std::string& output) {
  const std::string cmd = testing::BinPath("stride") + " " + args + " 2>&1";
  FILE* pipe = popen(cmd.c_str(), "r");
  char buf[512];
  output.clear();
  while (fgets(buf, sizeof(buf), pipe)) output += buf;
  const int status = pclose(pipe);
  return WEXITSTATUS(status);
}

TEST(Scenario, MalformedYamlIsRejectedAndNothingIsWritten) {
  const std::string dir = testing::ScratchDir();
  const std::string bad_syntax = dir + "/broken.yaml";
  std::ofstream(bad_syntax) << "seed: 1\nduration_s: [10\nscene: {type: flat}\n";
  std::string out;
  EXPECT_EQ(RunStride("run " + bad_syntax + " --results " + dir + "/results", out), 2);
  EXPECT_NE(out.find("broken.yaml:"), std::string::npos) << out;
  EXPECT_FALSE(fs::exists(dir + "/results"));

  const std::string typo = StandVariant(dir, "typo", "durration_s: 3\n");
  EXPECT_EQ(RunStride("run " + typo + " --results " + dir + "/results", out), 2);
  EXPECT_NE(out.find("unknown key 'durration_s'"), std::string::npos) << out;
  EXPECT_NE(out.find("typo.yaml:"), std::string::npos) << out;
  EXPECT_FALSE(fs::exists(dir + "/results"));
}

// the runner's pre-flight reads the scenario's controller config: bad input, nothing written
TEST(Scenario, BadControllerConfigStopsTheRunBeforeAnythingIsWritten) {
  const std::string dir = testing::ScratchDir();
  std::string config = testing::ReadFile(testing::SourcePath("config/controller/default.yaml"));
  config += "unexpected_key: 1\n";
  std::ofstream(dir + "/controller.yaml") << config;
  const std::string path = StandVariant(dir, "bad_controller", "controller_config: " + dir + "/controller.yaml\n", 1.0);
  const auto sc = scenario::LoadScenario(path);
  auto o = Options(dir + "/results");
  o.hang_timeout_s = 60;
  try {
    RunScenario(sc, o);
    FAIL() << "expected ConfigError";
  } catch (const config::ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("unknown key 'unexpected_key'"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(std::filesystem::exists(dir + "/results")) << "nothing is written for bad input";
}

}  // namespace
}  // namespace stride::runner
