// The runner's folder rules: names are single folder names, only folders with the
// runner's marker are replaced, nothing outside the results folder is ever removed.
// Everything happens in the test's scratch folder.
#include <gtest/gtest.h>

#include <signal.h>

#include <atomic>
#include <filesystem>
#include <fstream>
#include <utility>
#include <vector>

#include "config/strict_yaml.h"
#include "test_support/test_paths.h"
#include "tools/runner/metrics.h"
#include "tools/runner/run_folders.h"
#include "tools/runner/scenario_runner.h"

namespace stride::runner {
namespace {

namespace fs = std::filesystem;

std::string MakeVictim(const std::string& path) {
  fs::create_directories(path);
  std::ofstream(path + "/precious.txt") << "not the runner's\n";
  return path;
}
bool VictimIntact(const std::string& path) { return testing::ReadFile(path + "/precious.txt") == "not the runner's\n"; }

// the message of CheckFolderName, or "" when the name is valid
std::string NameError(const std::string& option, const std::string& name) {
  try {
    CheckFolderName(option, name);
  } catch (const config::ConfigError& e) {
    return e.what();
  }
  return "";
}

TEST(FolderNames, PlainNamesAreValid) {
  for (const std::string& name :
       std::vector<std::string>{"latest", "run", "20261213-214500", "v00", "trot_forward", "a.b", "x+y", "_tmp", "9",
                                std::string(kMaxFolderNameLength, 'a')}) {
    EXPECT_EQ(FolderNameProblem(name), "") << name;
  }
}

TEST(FolderNames, PathsAndOddNamesAreRefusedWithTheOptionAndTheValue) {
  struct Bad {
    std::string name;
    std::string why;
    std::string shown = "";  // how the message spells the name ("": as it is)
  };
  const std::vector<Bad> bad = {
      {"", "empty"},
      {".", "'.' and '..'"},
      {"..", "'.' and '..'"},
      {"../x", "'/'"},
      {"../../x", "'/'"},
      {"/tmp/x", "'/'"},
      {"/", "'/'"},
      {"a/b", "'/'"},
      {"a/", "'/'"},
      {".stride-run", "start with"},
      {".hidden", "start with"},
      {"-rf", "start with"},
      {std::string("a\0b", 3), "NUL", "a\\x00b"},
      {"a b", "only letters"},
      {"a*b", "only letters"},
      {"a\nb", "byte 0x0a", "a\\x0ab"},
      {"na\xc3\xafve", "byte 0xc3", "na\\xc3\\xafve"},
      {std::string(kMaxFolderNameLength + 1, 'a'), "at most"},
  };
  for (const auto& b : bad) {
    const std::string e = NameError("--run", b.name);
    EXPECT_NE(e.find("--run '" + (b.shown.empty() ? b.name : b.shown) + "' is not a valid name: "), std::string::npos)
        << e;
    EXPECT_NE(e.find(b.why), std::string::npos) << e;
  }
  EXPECT_NE(NameError("--name", "..").find("--name '..' is not a valid name"), std::string::npos);
}

TEST(RunFolders, CreateWritesTheMarkerAndReplacesOnlyAFolderOfTheSameKind) {
  const std::string results = testing::ScratchDir() + "/results";
  const std::string run = CreateRunFolder(results, results + "/stand/latest", FolderKind::kRun);
  EXPECT_EQ(run, results + "/stand/latest");
  EXPECT_TRUE(HasRunMarker(run, FolderKind::kRun));
  EXPECT_FALSE(HasRunMarker(run, FolderKind::kBatch));
  std::ofstream(run + "/old.txt") << "from the last run\n";
  // a rerun replaces it
  CreateRunFolder(results, run, FolderKind::kRun);
  EXPECT_FALSE(fs::exists(run + "/old.txt"));
  EXPECT_TRUE(HasRunMarker(run, FolderKind::kRun));
  // a folder of another kind is not replaced
  const std::string batch = CreateRunFolder(results, results + "/batch/nightly", FolderKind::kBatch);
  std::ofstream(batch + "/summary.md") << "keep\n";
  EXPECT_THROW(CreateRunFolder(results, batch, FolderKind::kRun), config::ConfigError);
  EXPECT_TRUE(fs::exists(batch + "/summary.md"));
}

TEST(RunFolders, AFolderWithoutTheMarkerIsNeverReplaced) {
  const std::string results = testing::ScratchDir() + "/results";
  const std::string foreign = MakeVictim(results + "/stand/latest");
  try {
    CreateRunFolder(results, foreign, FolderKind::kRun);
    ADD_FAILURE() << "replaced a folder the runner did not make";
  } catch (const config::ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find(foreign), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find(kRunMarker), std::string::npos) << e.what();
  }
  EXPECT_TRUE(VictimIntact(foreign));
  EXPECT_THROW(RemoveRunFolder(results, foreign, FolderKind::kRun), config::ConfigError);
  EXPECT_TRUE(VictimIntact(foreign));
  // a marker that is a link, or a marker of the wrong kind, does not count
  fs::create_symlink("/dev/null", foreign + "/" + kRunMarker);
  EXPECT_THROW(RemoveRunFolder(results, foreign, FolderKind::kRun), config::ConfigError);
  fs::remove(foreign + "/" + kRunMarker);
  std::ofstream(foreign + "/" + kRunMarker) << "something else\n";
  EXPECT_THROW(RemoveRunFolder(results, foreign, FolderKind::kRun), config::ConfigError);
  EXPECT_TRUE(VictimIntact(foreign));
  // a file where a folder would go is not replaced either
  std::ofstream(results + "/stand/a_file") << "x\n";
  EXPECT_THROW(CreateRunFolder(results, results + "/stand/a_file", FolderKind::kRun), config::ConfigError);
  EXPECT_TRUE(fs::is_regular_file(results + "/stand/a_file"));
}

TEST(RunFolders, NothingOutsideTheResultsFolderIsRemovedEvenWithAMarker) {
  const std::string dir = testing::ScratchDir();
  const std::string results = dir + "/results";
  fs::create_directories(results);
  // made by the runner (marker and all), but not inside this results folder
  const std::string outside = MakeVictim(dir + "/elsewhere");
  WriteRunMarker(outside, FolderKind::kRun);
  for (const std::string& path : std::vector<std::string>{
           outside, results + "/../elsewhere", results + "/x/../../elsewhere", results, results + "/.", dir}) {
    EXPECT_THROW(RemoveRunFolder(results, path, FolderKind::kRun), config::ConfigError) << path;
    EXPECT_TRUE(VictimIntact(outside)) << path;
  }
  // nor through a link inside the results folder that leads out of it
  fs::create_directories(results + "/stand");
  fs::create_directory_symlink(outside, results + "/stand/link");
  EXPECT_THROW(RemoveRunFolder(results, results + "/stand/link", FolderKind::kRun), config::ConfigError);
  fs::create_directory_symlink(dir, results + "/linked_scenario");
  EXPECT_THROW(RemoveRunFolder(results, results + "/linked_scenario/elsewhere", FolderKind::kRun), config::ConfigError);
  EXPECT_TRUE(VictimIntact(outside));
  EXPECT_TRUE(fs::is_symlink(results + "/stand/link"));
}

TEST(RunFolders, RunScenarioRefusesARunNameThatLeavesTheResultsFolder) {
  const std::string dir = testing::ScratchDir();
  const std::string victim = MakeVictim(dir + "/victim");
  const auto sc = scenario::LoadScenario(testing::SourcePath("scenarios/stand.yaml"));
  RunOptions o;
  o.results_dir = dir + "/results";
  o.bin_dir = dir + "/no_binaries_here";  // nothing may start either
  o.source_dir = STRIDE_SOURCE_DIR;
  for (const std::string& name : std::vector<std::string>{"../../victim", dir + "/victim", "..", "a/b"}) {
    o.run_name = name;
    EXPECT_THROW(RunScenario(sc, o), config::ConfigError) << name;
    EXPECT_TRUE(fs::exists(victim + "/precious.txt")) << name;
  }
  EXPECT_FALSE(fs::exists(dir + "/results"));
}

TEST(RunFolders, RunScenarioRefusesAScenarioNameThatIsNotAFolderName) {
  const std::string dir = testing::ScratchDir();
  auto sc = scenario::LoadScenario(testing::SourcePath("scenarios/stand.yaml"));
  sc.name = "..";
  RunOptions o;
  o.results_dir = dir + "/results";
  o.bin_dir = dir + "/no_binaries_here";
  o.source_dir = STRIDE_SOURCE_DIR;
  o.run_name = "x";
  EXPECT_THROW(RunScenario(sc, o), config::ConfigError);
  EXPECT_FALSE(fs::exists(dir + "/results"));
}

TEST(Interrupt, ARunInterruptedBeforeItStartsStartsNothingAndFails) {
  const std::string dir = testing::ScratchDir();
  const auto sc = scenario::LoadScenario(testing::SourcePath("scenarios/stand.yaml"));
  const std::atomic<int> stop{SIGTERM};
  RunOptions o;
  o.results_dir = dir + "/results";
  o.bin_dir = dir + "/no_binaries_here";
  o.source_dir = STRIDE_SOURCE_DIR;
  o.run_name = "run";
  o.stop_signal = &stop;
  const RunOutcome outcome = RunScenario(sc, o);
  EXPECT_EQ(outcome.interrupted_by, SIGTERM);
  EXPECT_EQ(outcome.sim.pid, 0);
  EXPECT_EQ(outcome.controller.pid, 0);
  EXPECT_NE(outcome.problem.find("interrupted by SIGTERM"), std::string::npos) << outcome.problem;
  EXPECT_TRUE(HasRunMarker(outcome.run_dir, FolderKind::kRun));
  const Metrics m = ComputeMetrics(sc, outcome);
  EXPECT_FALSE(m.passed);
  const nlohmann::ordered_json json = MetricsToJson(sc, outcome, m);
  EXPECT_TRUE(json.at("interrupted").get<bool>()) << json;
  EXPECT_EQ(json.at("interrupt_signal").get<std::string>(), "SIGTERM") << json;
}

}  // namespace
}  // namespace stride::runner
