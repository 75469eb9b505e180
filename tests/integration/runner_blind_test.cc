// `stride run --blind` and `stride batch --with-blind` end to end (short stands, about
// 15 s in all): the controller gets --blind, the run folder (run.json) and metrics.json
// record it, and a batch runs each scenario both ways side by side with its success
// rate by terrain kind.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>

#include "common/json_file.h"
#include "test_support/scenario_files.h"
#include "test_support/test_paths.h"

namespace stride {
namespace {

namespace fs = std::filesystem;

using testing::ShortStand;
using testing::Stride;

bool HasArg(const nlohmann::json& run, const std::string& arg) {
  const auto& args = run["controller_args"];
  return std::find(args.begin(), args.end(), arg) != args.end();
}

TEST(RunnerBlind, RunBlindPassesTheFlagAndRecordsIt) {
  const std::string dir = testing::ScratchDir();
  const std::string scenario = ShortStand(dir, "stand_blind", 3.5);
  ASSERT_EQ(Stride(dir, "run " + scenario + " --blind --run blind --results " + dir + "/results"), 0)
      << testing::ReadFile(dir + "/out.txt");
  EXPECT_NE(testing::ReadFile(dir + "/out.txt").find("scenario stand_blind (blind): PASSED"), std::string::npos)
      << testing::ReadFile(dir + "/out.txt");
  const std::string run = dir + "/results/stand_blind/blind";
  const nlohmann::json metrics = common::ReadJsonFile(run + "/metrics.json");
  EXPECT_TRUE(metrics["blind"].get<bool>());
  EXPECT_TRUE(metrics["passed"].get<bool>());
  const nlohmann::json record = common::ReadJsonFile(run + "/run.json");
  EXPECT_TRUE(record["blind"].get<bool>());
  EXPECT_TRUE(HasArg(record, "--blind")) << record.dump();

  // the same scenario with the map: nothing says blind
  ASSERT_EQ(Stride(dir, "run " + scenario + " --run map --results " + dir + "/results"), 0);
  const std::string map_run = dir + "/results/stand_blind/map";
  EXPECT_FALSE(common::ReadJsonFile(map_run + "/metrics.json")["blind"].get<bool>());
  const nlohmann::json map_record = common::ReadJsonFile(map_run + "/run.json");
  EXPECT_FALSE(map_record["blind"].get<bool>());
  EXPECT_FALSE(HasArg(map_record, "--blind"));
  // a fair comparison: the same scene and command timeline
  EXPECT_EQ(testing::ReadFile(run + "/scene.xml"), testing::ReadFile(map_run + "/scene.xml"));
  EXPECT_EQ(testing::ReadFile(run + "/commands.yaml"), testing::ReadFile(map_run + "/commands.yaml"));
}

TEST(RunnerBlind, BatchListWithBlindRunsEachScenarioBothWays) {
  const std::string dir = testing::ScratchDir();
  ShortStand(dir, "stand_both", 3.5);
  std::ofstream(dir + "/list.yaml") << "description: one stand, both ways\nruns:\n  - {scenario: stand_both.yaml}\n";
  ASSERT_EQ(
      Stride(dir, "batch --list " + dir + "/list.yaml --with-blind --jobs 2 --results " + dir + "/results --name both"),
      0)
      << testing::ReadFile(dir + "/out.txt");
  const std::string batch = dir + "/results/batch/both";
  const nlohmann::json summary = common::ReadJsonFile(batch + "/summary.json");
  ASSERT_EQ(summary["rows"].size(), 2u);
  EXPECT_EQ(summary["rows"][0]["labels"]["perception"].get<std::string>(), "map");
  EXPECT_EQ(summary["rows"][1]["labels"]["perception"].get<std::string>(), "blind");
  EXPECT_EQ(summary["rows"][1]["run_dir"].get<std::string>(), "stand_both/blind");
  EXPECT_EQ(summary["rows"][1]["terrain"].get<std::string>(), "flat");
  EXPECT_TRUE(common::ReadJsonFile(batch + "/stand_both/blind/metrics.json")["blind"].get<bool>());
  EXPECT_FALSE(common::ReadJsonFile(batch + "/stand_both/run/metrics.json")["blind"].get<bool>());
  ASSERT_EQ(summary["by_terrain"].size(), 2u);
  EXPECT_EQ(summary["by_terrain"][1]["terrain"].get<std::string>(), "flat");
  EXPECT_EQ(summary["by_terrain"][1]["perception"].get<std::string>(), "blind");
  EXPECT_EQ(summary["by_terrain"][1]["runs"].get<int>(), 1);
  EXPECT_EQ(summary["by_terrain"][1]["success_rate"].get<double>(), 1.0);
  const std::string md = testing::ReadFile(batch + "/summary.md");
  EXPECT_NE(md.find("| scenario | perception | result |"), std::string::npos) << md;
  EXPECT_NE(md.find("## Success by terrain\n\n| terrain | map | blind |\n|---|---|---|\n"
                    "| flat | 1 of 1 (100 %) | 1 of 1 (100 %) |"),
            std::string::npos)
      << md;
  EXPECT_NE(md.find("| stand | 1 of 1 (100 %) | 1 of 1 (100 %) |"), std::string::npos) << md;
}

TEST(RunnerBlind, BatchRefusesTheSameScenarioTwiceTheSameWay) {
  const std::string dir = testing::ScratchDir();
  ShortStand(dir, "stand_twice", 2.0);
  std::ofstream(dir + "/list.yaml") << "runs:\n  - {scenario: stand_twice.yaml, blind: true}\n";
  EXPECT_EQ(Stride(dir, "batch " + dir + "/stand_twice.yaml --list " + dir + "/list.yaml --blind --results " + dir +
                            "/results"),
            2);
  EXPECT_NE(testing::ReadFile(dir + "/out.txt").find("is already in the batch blind"), std::string::npos)
      << testing::ReadFile(dir + "/out.txt");
  EXPECT_FALSE(fs::exists(dir + "/results"));
}

}  // namespace
}  // namespace stride
