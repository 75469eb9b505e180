// `stride batch` and `stride sweep` end to end: the real stride binary runs short
// stand scenarios (lock-step, headless) and writes its summary table.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>

#include "common/json_file.h"
#include "test_support/scenario_files.h"
#include "test_support/test_paths.h"
#include "tools/runner/metrics.h"

namespace stride {
namespace {

namespace fs = std::filesystem;

using testing::ShortStand;
using testing::Stride;

TEST(Batch, RunsEveryScenarioAndTabulatesPassAndFail) {
  const std::string dir = testing::ScratchDir();
  const std::string a = ShortStand(dir, "stand_a", 4.0);
  const std::string b = ShortStand(dir, "stand_b", 4.0);
  // unreachable height target: must fail that check, and the batch with it
  std::string failing = ShortStand(dir, "stand_too_high", 4.0);
  std::string text = testing::ReadFile(failing);
  text.replace(text.find("target: 0.559"), 13, "target: 0.700");
  std::ofstream(failing) << text;

  const int code =
      Stride(dir, "batch " + a + " " + b + " " + failing + " --jobs 2 --results " + dir + "/results --name nightly");
  EXPECT_EQ(code, 1) << testing::ReadFile(dir + "/out.txt");
  const std::string batch = dir + "/results/batch/nightly";
  nlohmann::json summary = common::ReadJsonFile(batch + "/summary.json");
  EXPECT_EQ(summary["runs"].get<int>(), 3);
  EXPECT_EQ(summary["passed"].get<int>(), 2);
  nlohmann::json rows = summary["rows"];
  ASSERT_EQ(rows.size(), 3u);
  // rows in the order given, whatever order the jobs finished in
  EXPECT_EQ(rows[0]["labels"]["scenario"].get<std::string>(), "stand_a");
  EXPECT_EQ(rows[2]["labels"]["scenario"].get<std::string>(), "stand_too_high");
  EXPECT_TRUE(rows[0]["passed"].get<bool>());
  EXPECT_TRUE(rows[1]["passed"].get<bool>());
  EXPECT_FALSE(rows[2]["passed"].get<bool>());
  EXPECT_NE(rows[2]["failure"].get<std::string>().find("base_height_error_after_settle"), std::string::npos);
  EXPECT_NEAR(rows[0]["simulated_s"].get<double>(), 4.0, 0.01);
  // each run has its own folder with its metrics
  nlohmann::json m = common::ReadJsonFile(batch + "/" + rows[1]["run_dir"].get<std::string>() + "/metrics.json");
  EXPECT_EQ(m["scenario"].get<std::string>(), "stand_b");
  EXPECT_TRUE(m["passed"].get<bool>());
  const std::string md = testing::ReadFile(batch + "/summary.md");
  EXPECT_NE(md.find("| stand_a | PASS |"), std::string::npos) << md;
  EXPECT_NE(md.find("| stand_too_high | **FAIL** |"), std::string::npos) << md;
  EXPECT_NE(md.find("2 of 3 runs passed"), std::string::npos) << md;
}

TEST(Batch, ABadScenarioStopsTheBatchBeforeAnythingRuns) {
  const std::string dir = testing::ScratchDir();
  const std::string good = ShortStand(dir, "stand_ok", 2.0);
  const std::string bad = ShortStand(dir, "stand_bad", 2.0, "duraton_s: 3\n");
  EXPECT_EQ(Stride(dir, "batch " + good + " " + bad + " --results " + dir + "/results --name x"), 2);
  const std::string out = testing::ReadFile(dir + "/out.txt");
  EXPECT_NE(out.find("stand_bad.yaml"), std::string::npos) << out;
  EXPECT_NE(out.find("duraton_s"), std::string::npos) << out;
  EXPECT_FALSE(fs::exists(dir + "/results")) << "nothing is written for bad input";
}

// height of the base at simulated time t from a run's sim_log.csv
double BaseHeightAt(const std::string& run_dir, double t) {
  const auto log = runner::ReadCsv(run_dir + "/sim_log.csv");
  const int tc = log.Column("t"), zc = log.Column("pz");
  for (const auto& row : log.rows) {
    if (row[tc] >= t) return row[zc];
  }
  return 0.0;
}

TEST(Sweep, EveryVariantRunsWithItsOwnValue) {
  const std::string dir = testing::ScratchDir();
  const std::string scenario = ShortStand(dir, "stand_short", 4.0);
  const std::string sweep = dir + "/standup.yaml";
  std::ofstream(sweep) << "description: stand-up blend duration\n"
                       << "scenario: " << scenario << "\n"
                       << "parameters:\n"
                       << "  - {file: config/controller/default.yaml, key: stand.duration_s, values: [1.0, 3.0]}\n";
  const int code = Stride(dir, "sweep " + sweep + " --jobs 2 --results " + dir + "/results --name grid");
  EXPECT_EQ(code, 0) << testing::ReadFile(dir + "/out.txt");
  const std::string out_dir = dir + "/results/sweeps/standup/grid";
  nlohmann::json summary = common::ReadJsonFile(out_dir + "/summary.json");
  ASSERT_EQ(summary["rows"].size(), 2u);
  EXPECT_EQ(summary["rows"][0]["labels"]["variant"].get<std::string>(), "v00");
  EXPECT_EQ(summary["rows"][0]["labels"]["stand.duration_s"].get<std::string>(), "1.0");
  EXPECT_EQ(summary["rows"][1]["labels"]["stand.duration_s"].get<std::string>(), "3.0");
  EXPECT_TRUE(fs::exists(out_dir + "/sweep.yaml"));
  // the value took effect: the 1 s stand-up is up well before the 3 s one
  const double z_fast = BaseHeightAt(out_dir + "/stand_short/v00", 1.2);
  const double z_slow = BaseHeightAt(out_dir + "/stand_short/v01", 1.2);
  EXPECT_GT(z_fast, z_slow + 0.05) << "fast " << z_fast << " slow " << z_slow;
  const std::string md = testing::ReadFile(out_dir + "/summary.md");
  EXPECT_NE(md.find("| variant | stand.duration_s | result |"), std::string::npos) << md;
}

TEST(Sweep, AVariantTheControllerRejectsStopsTheSweepBeforeAnythingRuns) {
  const std::string dir = testing::ScratchDir();
  const std::string scenario = ShortStand(dir, "stand_short", 2.0);
  const std::string sweep = dir + "/bad_value.yaml";
  std::ofstream(sweep) << "description: one good, one bad value\n"
                       << "scenario: " << scenario << "\n"
                       << "parameters:\n"
                       << "  - {file: config/controller/default.yaml, key: stand.duration_s, values: [1.0, -1.0]}\n";
  EXPECT_EQ(Stride(dir, "sweep " + sweep + " --results " + dir + "/results --name grid"), 2);
  const std::string out = testing::ReadFile(dir + "/out.txt");
  EXPECT_NE(out.find("stand.duration_s = -1.0"), std::string::npos) << out;
  EXPECT_NE(out.find("'stand.duration_s' = -1 must be in (0, 60]"), std::string::npos) << out;
  EXPECT_FALSE(fs::exists(dir + "/results/sweeps/bad_value/grid"));
  EXPECT_FALSE(fs::exists(dir + "/results/sweeps/bad_value/grid.partial"));
}

TEST(Sweep, DryRunListsTheVariantsAndWritesNothing) {
  const std::string dir = testing::ScratchDir();
  EXPECT_EQ(Stride(dir, "sweep " + testing::SourcePath("sweeps/slack_weights.yaml") + " --dry-run --results " + dir +
                            "/results"),
            0);
  const std::string out = testing::ReadFile(dir + "/out.txt");
  EXPECT_NE(out.find("3 variants"), std::string::npos) << out;
  EXPECT_NE(out.find("v02  slacks.soft_penalty.lambda_quad = 1.0e5"), std::string::npos) << out;
  EXPECT_FALSE(fs::exists(dir + "/results"));
}

}  // namespace
}  // namespace stride
