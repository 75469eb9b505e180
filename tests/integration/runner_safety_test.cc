// The stride CLI as a careful tenant of the machine, end to end with the real
// executables: run / batch / sweep names cannot reach outside the results folder,
// and a folder the runner did not make is never replaced.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>
#include <yaml-cpp/yaml.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <thread>
#include <vector>

#include "test_support/scenario_files.h"
#include "test_support/test_paths.h"

namespace stride {
namespace {

namespace fs = std::filesystem;

// stand.yaml shortened to `duration_s`, under `name`, with `extra` appended
std::string ShortStand(const std::string& dir, const std::string& name, double duration_s,
                       const std::string& extra = "") {
  return testing::WriteScenarioVariant(dir, "scenarios/stand.yaml", name,
                                       {{"duration_s: 10.0", "duration_s: " + std::to_string(duration_s)}}, extra);
}

// Runs `stride <args>` to the end with its output in <dir>/out.txt; returns the exit code.
int Stride(const std::string& dir, const std::string& args) {
  const std::string command = testing::BinPath("stride") + " " + args + " > " + dir + "/out.txt 2>&1";
  const int status = std::system(command.c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

// A folder that stands for someone else's data: one file in it.
std::string MakeVictim(const std::string& path) {
  fs::create_directories(path);
  std::ofstream(path + "/precious.txt") << "not the runner's\n";
  return path;
}
bool VictimIntact(const std::string& path) {
  return testing::ReadFile(path + "/precious.txt") == "not the runner's\n" &&
         std::distance(fs::directory_iterator(path), fs::directory_iterator{}) == 1;
}

// A fresh folder under /tmp (mkdtemp), removed by the destructor.
struct TmpDir {
  std::string path;
  TmpDir() {
    char pattern[] = "/tmp/stride-victim-XXXXXX";
    path = mkdtemp(pattern);
  }
  ~TmpDir() { fs::remove_all(path); }
};

TEST(RunNames, ARelativePathIsRefusedAndItsTargetSurvives) {
  const std::string dir = testing::ScratchDir();
  const std::string scenario = ShortStand(dir, "stand_short", 1.0);
  const std::string victim = MakeVictim(dir + "/victim");
  // results/stand_short/../../victim is <dir>/victim
  EXPECT_EQ(Stride(dir, "run " + scenario + " --results " + dir + "/results --run ../../victim"), 2);
  const std::string out = testing::ReadFile(dir + "/out.txt");
  EXPECT_NE(out.find("--run"), std::string::npos) << out;
  EXPECT_NE(out.find("'../../victim'"), std::string::npos) << out;
  EXPECT_TRUE(VictimIntact(victim));
  EXPECT_FALSE(fs::exists(dir + "/results")) << "nothing is written for bad input";
}

TEST(RunNames, AnAbsolutePathIsRefusedAndItsTargetSurvives) {
  const std::string dir = testing::ScratchDir();
  const std::string scenario = ShortStand(dir, "stand_short", 1.0);
  const TmpDir tmp;
  MakeVictim(tmp.path);
  EXPECT_EQ(Stride(dir, "run " + scenario + " --results " + dir + "/results --run " + tmp.path), 2);
  const std::string out = testing::ReadFile(dir + "/out.txt");
  EXPECT_NE(out.find("--run '" + tmp.path + "'"), std::string::npos) << out;
  EXPECT_TRUE(VictimIntact(tmp.path));
  EXPECT_FALSE(fs::exists(dir + "/results"));
}

TEST(RunNames, BatchAndSweepNamesAreCheckedToo) {
  const std::string dir = testing::ScratchDir();
  const std::string scenario = ShortStand(dir, "stand_short", 1.0);
  const std::string victim = MakeVictim(dir + "/results/victim");
  // results/batch/../victim and results/sweeps/standup/../../victim are results/victim
  EXPECT_EQ(Stride(dir, "batch " + scenario + " --results " + dir + "/results --name ../victim"), 2);
  EXPECT_NE(testing::ReadFile(dir + "/out.txt").find("--name '../victim'"), std::string::npos)
      << testing::ReadFile(dir + "/out.txt");
  EXPECT_TRUE(VictimIntact(victim));
  const std::string sweep = dir + "/standup.yaml";
  std::ofstream(sweep) << "description: one variant\n"
                       << "scenario: " << scenario << "\n"
                       << "parameters:\n"
                       << "  - {file: config/controller/default.yaml, key: stand.duration_s, values: [1.0]}\n";
  EXPECT_EQ(Stride(dir, "sweep " + sweep + " --results " + dir + "/results --name ../../victim"), 2);
  EXPECT_NE(testing::ReadFile(dir + "/out.txt").find("--name '../../victim'"), std::string::npos)
      << testing::ReadFile(dir + "/out.txt");
  EXPECT_TRUE(VictimIntact(victim));
  EXPECT_FALSE(fs::exists(dir + "/results/batch"));
  EXPECT_FALSE(fs::exists(dir + "/results/sweeps"));
}

TEST(RunFolders, OnlyAFolderTheRunnerMadeIsReplaced) {
  const std::string dir = testing::ScratchDir();
  const std::string scenario = ShortStand(dir, "stand_short", 0.5);
  // a folder where the run would go, not made by the runner
  const std::string foreign = MakeVictim(dir + "/results/stand_short/latest");
  EXPECT_EQ(Stride(dir, "run " + scenario + " --results " + dir + "/results --run latest"), 2);
  const std::string out = testing::ReadFile(dir + "/out.txt");
  EXPECT_NE(out.find(".stride-run"), std::string::npos) << out;
  EXPECT_TRUE(VictimIntact(foreign));
  // a run folder the runner made is replaced by a rerun under the same name
  const std::string args = "run " + scenario + " --results " + dir + "/results --run mine";
  Stride(dir, args);
  const std::string run = dir + "/results/stand_short/mine";
  ASSERT_TRUE(fs::exists(run + "/metrics.json")) << testing::ReadFile(dir + "/out.txt");
  EXPECT_TRUE(fs::exists(run + "/.stride-run"));
  std::ofstream(run + "/left_over.txt") << "from the first run\n";
  Stride(dir, args);
  EXPECT_TRUE(fs::exists(run + "/metrics.json")) << testing::ReadFile(dir + "/out.txt");
  EXPECT_FALSE(fs::exists(run + "/left_over.txt")) << "the first run's folder was replaced";
}

}  // namespace
}  // namespace stride
