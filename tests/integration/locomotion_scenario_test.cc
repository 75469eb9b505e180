// Locomotion scenarios end to end (stride -> stride-sim + stride-controller, lock-step,
// no video): each scenario file must pass all of its criteria (no fall, velocity
// tracking, stance slip, hip-to-foot distance, no safety trip), and the robot must
// actually have walked (the planner ran and the base moved as commanded).
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>

#include "common/json_file.h"
#include "test_support/scenario_files.h"
#include "test_support/test_paths.h"
#include "tools/runner/metrics.h"
#include "tools/runner/scenario_runner.h"

namespace stride::runner {
namespace {

class LocomotionScenario : public ::testing::TestWithParam<const char*> {};

TEST_P(LocomotionScenario, Passes) {
  RunOptions o = testing::BuildRunOptions(testing::ScratchDir());
  const auto sc = scenario::LoadScenario(testing::SourcePath(std::string("scenarios/") + GetParam() + ".yaml"));
  ASSERT_FALSE(sc.commands.empty());
  ASSERT_TRUE(sc.criteria.velocity_tracking.has_value());
  const auto outcome = RunScenario(sc, o);
  const auto m = ComputeMetrics(sc, outcome);
  for (const auto& c : m.checks) EXPECT_TRUE(c.passed) << c.name << " = " << c.value << " (limit " << c.limit << ")";
  EXPECT_TRUE(m.passed) << outcome.problem;
  EXPECT_GT(m.velocity_samples, 1000);
  EXPECT_GT(m.stance_phases, 10);
  nlohmann::json c = common::ReadJsonFile(outcome.run_dir + "/controller_summary.json");
  EXPECT_TRUE(c["locomotion_started"].get<bool>());
  EXPECT_GT(c["planner_cycles"].get<int>(), 100);
  EXPECT_EQ(c["gait_mode_at_end"].get<std::string>(), "stand");
}

// Lock-step walking with the planner inline is deterministic: two runs of the same
// (shortened) trot scenario give bit-identical simulator logs.
TEST(LocomotionScenarioDeterminism, LockstepTrotRunsAreBitIdentical) {
  const std::string dir = testing::ScratchDir();
  const auto sc = scenario::LoadScenario(testing::WriteScenarioVariant(dir, "scenarios/trot_forward.yaml", "trot_short",
                                                                       {{"duration_s: 26.0", "duration_s: 7.0"}}));
  const auto a = testing::ExpectBitIdenticalRuns(sc, dir + "/results");
  ASSERT_TRUE(a.problem.empty()) << a.problem;
  nlohmann::json c = common::ReadJsonFile(a.run_dir + "/controller_summary.json");
  EXPECT_GT(c["planner_cycles"].get<int>(), 50) << "the planner ran during the compared runs";
}

INSTANTIATE_TEST_SUITE_P(Flat, LocomotionScenario,
                         ::testing::Values("trot_in_place", "trot_forward", "stand_walk_stand", "trot_lateral",
                                           "trot_turn", "static_walk", "flying_trot", "dynamic_lateral_walk", "pace",
                                           "flying_pace", "trot_push", "gait_switch", "trot_forward_realistic",
                                           "trot_forward_ground_truth"));

}  // namespace
}  // namespace stride::runner
