// Randomized terrain suites (tools/runner/suite.h): the same seed gives byte-identical
// files, every case is a valid scenario within the documented ranges, and the batch
// file lists them all.
#include "tools/runner/suite.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>

#include "config/strict_yaml.h"
#include "scenarios/parser/scenario.h"
#include "test_support/test_paths.h"
#include "tools/runner/batch.h"
#include "tools/runner/batch_file.h"
#include "tools/runner/preflight.h"

namespace stride::runner {
namespace {

namespace fs = std::filesystem;

// every file under `dir` (relative path -> bytes)
std::map<std::string, std::string> Files(const std::string& dir) {
  std::map<std::string, std::string> files;
  for (const auto& entry : fs::recursive_directory_iterator(dir)) {
    if (entry.is_regular_file()) files[fs::relative(entry.path(), dir).string()] = testing::ReadFile(entry.path());
  }
  return files;
}

TEST(Suite, SameSeedGivesByteIdenticalFiles) {
  const std::string dir = testing::ScratchDir();
  WriteSuite(GenerateSuite(7, 40), dir + "/a");
  WriteSuite(GenerateSuite(7, 40), dir + "/b");
  const auto a = Files(dir + "/a"), b = Files(dir + "/b");
  EXPECT_EQ(a.size(), 40u + 2u);  // cases, batch.yaml, marker
  EXPECT_EQ(a, b);
  // a longer suite of the same seed starts with the same cases
  const Suite longer = GenerateSuite(7, 41);
  EXPECT_EQ(longer.cases[39].text.substr(longer.cases[39].text.find('\n')),
            a.at("cases/" + longer.cases[39].name + ".yaml")
                .substr(a.at("cases/" + longer.cases[39].name + ".yaml").find('\n')));
}

TEST(Suite, OtherSeedGivesOtherCases) {
  const Suite a = GenerateSuite(7, 12), b = GenerateSuite(8, 12);
  int differ = 0;
  for (size_t i = 0; i < a.cases.size(); ++i) differ += a.cases[i].text != b.cases[i].text;
  EXPECT_EQ(differ, 12);
}

TEST(Suite, KindsGoRoundAndEveryCaseIsAValidScenarioInRange) {
  const std::string dir = testing::ScratchDir();
  const Suite suite = GenerateSuite(3, 120);
  const std::string batch_path = WriteSuite(suite, dir);
  const BatchFile batch = LoadBatchFile(batch_path);
  ASSERT_EQ(batch.runs.size(), suite.cases.size());
  std::map<std::string, int> per_kind, per_gait;
  std::set<std::string> names;
  for (size_t i = 0; i < suite.cases.size(); ++i) {
    const SuiteCase& c = suite.cases[i];
    SCOPED_TRACE(c.name);
    EXPECT_EQ(batch.runs[i].scenario, dir + "/cases/" + c.name + ".yaml");
    EXPECT_FALSE(batch.runs[i].blind);
    EXPECT_TRUE(names.insert(c.name).second);
    const scenario::Scenario sc = scenario::LoadScenario(batch.runs[i].scenario);  // strict: throws on any problem
    EXPECT_NO_THROW(PreflightScenario(sc, STRIDE_SOURCE_DIR));
    EXPECT_EQ(scenes::TerrainKind(sc.scene), c.kind);
    EXPECT_EQ(c.kind.rfind(kSuiteKinds[i % kSuiteKinds.size()], 0), 0u) << "kinds go round in case order";
    ++per_kind[kSuiteKinds[i % kSuiteKinds.size()]];
    ++per_gait[c.gait];
    // the scene's numbers in the documented ranges
    const auto& s = sc.scene;
    switch (s.type) {
      case scenes::TerrainType::kStep:
        EXPECT_GE(s.step.height, 0.05 - 1e-9);
        EXPECT_LE(s.step.height, 0.22 + 1e-9);
        break;
      case scenes::TerrainType::kSlantedStep:
        EXPECT_GE(s.slanted_step.step.height, 0.05 - 1e-9);
        EXPECT_LE(s.slanted_step.step.height, 0.22 + 1e-9);
        EXPECT_GE(s.slanted_step.angle_deg, 0.0);
        EXPECT_LE(s.slanted_step.angle_deg, 45.0);
        // the edge crosses the walking line 1.5 m ahead
        EXPECT_NEAR(s.slanted_step.step.distance / std::cos(s.slanted_step.angle_deg * M_PI / 180.0), 1.5, 1e-3);
        break;
      case scenes::TerrainType::kRubble: {
        const double area = (s.rubble.x_max - s.rubble.x_min) * (s.rubble.y_max - s.rubble.y_min);
        EXPECT_GE(s.rubble.count / area, 2.0);
        EXPECT_LE(s.rubble.count / area, 12.0);
        EXPECT_LE(s.rubble.height_max, 0.10 + 1e-9);
        EXPECT_GE(s.rubble.height_max, 0.03 - 1e-9);
        break;
      }
      case scenes::TerrainType::kStairs:
        EXPECT_GE(s.stairs.rise, 0.10 - 1e-9);
        EXPECT_LE(s.stairs.rise, 0.18 + 1e-9);
        EXPECT_GE(s.stairs.count, 3);
        EXPECT_LE(s.stairs.count, 5);
        break;
      case scenes::TerrainType::kFlat: ADD_FAILURE() << "no flat cases"; break;
    }
    // one walk at the case's gait and speed; the goal before the walk ends
    ASSERT_EQ(sc.commands.size(), 3u);
    EXPECT_EQ(sc.commands[1].gait, c.gait);
    EXPECT_EQ(GaitOf(sc), c.gait);
    EXPECT_EQ(sc.commands[1].velocity[0], c.speed);
    EXPECT_GE(c.speed, 0.15 - 1e-9);
    EXPECT_LE(c.speed, (c.gait == "trot" ? 0.50 : 0.20) + 1e-9);
    ASSERT_TRUE(sc.criteria.reach.has_value());
    EXPECT_EQ(sc.criteria.reach->by_s, sc.commands[2].t);
    // walking to the end of the walk at the commanded speed (less the ramp) passes the goal by 1 m
    EXPECT_GE(c.speed * (sc.commands[2].t - sc.commands[1].t - 1.0), *sc.criteria.reach->x_min + 1.0 - 1e-9);
    EXPECT_EQ(sc.duration_s, sc.commands[2].t + 3.0);
    ASSERT_TRUE(sc.depth_camera.has_value());
    EXPECT_EQ(sc.depth_camera->model, hal::DepthModel::kStereoNoise);
    EXPECT_EQ(sc.criteria.max_tilt_deg, 15.0);
    EXPECT_EQ(sc.criteria.max_stance_slip_m, 0.02);
    EXPECT_TRUE(sc.criteria.no_body_contact);
    EXPECT_TRUE(sc.criteria.no_safety_trips);
  }
  for (const char* kind : kSuiteKinds) EXPECT_EQ(per_kind[kind], 20) << kind;
  EXPECT_GT(per_gait["trot"], 40);
  EXPECT_GT(per_gait["static_walk"], 40);
}

TEST(Suite, RefusesAFolderItDidNotWriteAndReplacesOneItDid) {
  const std::string dir = testing::ScratchDir();
  fs::create_directories(dir + "/mine");
  std::ofstream(dir + "/mine/notes.txt") << "keep\n";
  EXPECT_THROW(WriteSuite(GenerateSuite(1, 3), dir + "/mine"), config::ConfigError);
  EXPECT_EQ(testing::ReadFile(dir + "/mine/notes.txt"), "keep\n");
  EXPECT_FALSE(fs::exists(dir + "/mine/batch.yaml"));
  // a suite folder is regenerated: the cases of the old suite are gone
  WriteSuite(GenerateSuite(1, 6), dir + "/suite");
  WriteSuite(GenerateSuite(2, 3), dir + "/suite");
  EXPECT_EQ(Files(dir + "/suite"), [&] {
    WriteSuite(GenerateSuite(2, 3), dir + "/fresh");
    return Files(dir + "/fresh");
  }());
  EXPECT_THROW(GenerateSuite(1, 0), std::invalid_argument);
}

}  // namespace
}  // namespace stride::runner
