// The robustness suite end to end (stride -> stride-sim + stride-controller, lock-step):
// every scenario of scenarios/robustness/ (trot and static walk on flat ground, robot mass
// +-10 %, friction 0.5-1.0, a 60-150 N push in a horizontal direction, one tick of command
// latency, or the simulator on a perturbed copy of the robot) must pass all its criteria.
// ctest: `test_robustness_scenarios` (label robustness, not in the default run) runs all;
// `test_robustness_subset` (default run) runs Subset.* and the determinism check.
#include <gtest/gtest.h>

#include <filesystem>

#include "common/json_file.h"
#include "test_support/scenario_files.h"
#include "test_support/test_paths.h"
#include "tools/runner/metrics.h"
#include "tools/runner/scenario_runner.h"

namespace stride::runner {
namespace {

void ExpectPasses(const std::string& name) {
  const RunOptions o = testing::BuildRunOptions(testing::ScratchDir());
  const auto sc = scenario::LoadScenario(testing::SourcePath("scenarios/robustness/" + name + ".yaml"));
  ASSERT_TRUE(sc.sim.perturbations.any());
  const auto outcome = RunScenario(sc, o);
  const auto m = ComputeMetrics(sc, outcome);
  for (const auto& c : m.checks) EXPECT_TRUE(c.passed) << c.name << " = " << c.value << " (limit " << c.limit << ")";
  EXPECT_TRUE(m.passed) << outcome.problem;
  EXPECT_GT(m.stance_phases, 10) << "the robot walked";
  const nlohmann::json c = common::ReadJsonFile(outcome.run_dir + "/controller_summary.json");
  EXPECT_TRUE(c["locomotion_started"].get<bool>());
  EXPECT_EQ(c["gait_mode_at_end"].get<std::string>(), "stand");
  // the simulator's scene includes the robot file the scenario names
  const std::string scene = testing::ReadFile(outcome.run_dir + "/scene.xml");
  EXPECT_NE(scene.find(std::filesystem::path(scenario::SimRobotModel(sc)).filename().string()), std::string::npos);
}

class All : public ::testing::TestWithParam<const char*> {};
TEST_P(All, Passes) { ExpectPasses(GetParam()); }
INSTANTIATE_TEST_SUITE_P(Robustness, All,
                         ::testing::Values("trot_heavy_mu05_push150_090", "trot_light_mu10_push150_270",
                                           "trot_heavy_mu10_push150_000", "trot_light_mu05_push150_180",
                                           "trot_heavy_mu07_push100_045", "trot_light_mu07_push60_225",
                                           "static_walk_heavy_mu05_push150_090", "static_walk_light_mu10_push150_270",
                                           "static_walk_heavy_mu10_push100_000", "static_walk_light_mu05_push100_180",
                                           "static_walk_heavy_mu07_push60_135", "static_walk_light_mu07_push120_315",
                                           "trot_model_mismatch_push100_300", "static_walk_model_mismatch_push80_060"));

// the default run's fixed subset: the slippery trot with the largest push (backwards),
// the heavy slippery static walk pushed 150 N sideways, and the trot on the simulator's
// own robot file
class Subset : public ::testing::TestWithParam<const char*> {};
TEST_P(Subset, Passes) { ExpectPasses(GetParam()); }
INSTANTIATE_TEST_SUITE_P(Robustness, Subset,
                         ::testing::Values("trot_light_mu05_push150_180", "static_walk_heavy_mu05_push150_090",
                                           "trot_model_mismatch_push100_300"));

// perturbations and the command latency keep lock-step runs bit for bit reproducible
TEST(Determinism, PerturbedLockstepRunsAreBitIdentical) {
  const std::string dir = testing::ScratchDir();
  const auto sc = scenario::LoadScenario(
      testing::WriteScenarioVariant(dir, "scenarios/robustness/trot_heavy_mu05_push150_090.yaml", "perturbed_short",
                                    {{"duration_s: 25.0", "duration_s: 7.0"},
                                     {"command_latency_ticks: 1",
                                      "command_latency_ticks: 2\n"
                                      "    payload: {mass_kg: 4, position_m: [0.1, 0, 0.1]}"},
                                     {"start_s: 12.0", "start_s: 5.5"},
                                     {"force: [0.0, 150.0, 0.0]", "force: [0.0, 80.0, 0.0]"}}));
  const auto a = testing::ExpectBitIdenticalRuns(sc, dir + "/results");
  ASSERT_TRUE(a.problem.empty()) << a.problem;
}

}  // namespace
}  // namespace stride::runner
