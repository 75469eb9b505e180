// The stride CLI as a careful tenant of the machine, end to end with the real
// executables: run / batch / sweep names cannot reach outside the results folder,
// a folder the runner did not make is never replaced, SIGINT / SIGTERM stop both
// child processes (controller first) and leave an interrupted metrics.json, and an
// injected fault is reported as injected, with the damped robot simulated and scored.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <thread>
#include <vector>

#include "common/json_file.h"
#include "test_support/scenario_files.h"
#include "test_support/test_paths.h"

namespace stride {
namespace {

namespace fs = std::filesystem;

using testing::ShortStand;
using testing::Stride;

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

// --- processes ---

struct ProcInfo {
  pid_t pid = 0;
  pid_t ppid = 0;
  pid_t pgrp = 0;
  std::string comm;
};

// Every process whose parent is `parent`, from /proc/<pid>/stat.
std::vector<ProcInfo> ChildrenOf(pid_t parent) {
  std::vector<ProcInfo> children;
  for (const auto& entry : fs::directory_iterator("/proc")) {
    const std::string name = entry.path().filename().string();
    if (name.find_first_not_of("0123456789") != std::string::npos) continue;
    const std::string stat = testing::ReadFile(entry.path().string() + "/stat");
    const auto open = stat.find('('), close = stat.rfind(')');
    if (open == std::string::npos || close == std::string::npos) continue;
    ProcInfo p;
    p.pid = std::stoi(name);
    p.comm = stat.substr(open + 1, close - open - 1);
    char state = 0;
    if (std::sscanf(stat.c_str() + close + 1, " %c %d %d", &state, &p.ppid, &p.pgrp) != 3) continue;
    if (p.ppid == parent) children.push_back(p);
  }
  return children;
}

// True while `pid` is a live (not zombie) process running `comm`.
bool StillRunning(pid_t pid, const std::string& comm) {
  const std::string stat = testing::ReadFile("/proc/" + std::to_string(pid) + "/stat");
  const auto close = stat.rfind(')');
  if (close == std::string::npos || stat.find("(" + comm + ")") == std::string::npos) return false;
  return stat.size() > close + 2 && stat[close + 2] != 'Z';
}

// `stride ARGS...` started in the background, output in `out`.
pid_t StartStride(const std::vector<std::string>& args, const std::string& out) {
  std::vector<std::string> all = {testing::BinPath("stride")};
  all.insert(all.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (auto& a : all) argv.push_back(a.data());
  argv.push_back(nullptr);
  const pid_t pid = fork();
  if (pid == 0) {
    if (!freopen(out.c_str(), "w", stdout) || !freopen(out.c_str(), "a", stderr)) _exit(126);
    execv(argv[0], argv.data());
    _exit(127);
  }
  return pid;
}

// Waits until `runner` has both children and `sim_log` has rows (both processes are in
// their loops); returns the children (empty on timeout).
std::vector<ProcInfo> WaitForRunning(pid_t runner, const std::string& sim_log) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  while (std::chrono::steady_clock::now() < deadline) {
    const auto children = ChildrenOf(runner);
    if (children.size() == 2 && fs::exists(sim_log) && fs::file_size(sim_log) > 0) return children;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  return {};
}

// Exit code of `pid` (-signal when it was killed), waiting at most `timeout_s`.
int WaitExit(pid_t pid, double timeout_s) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  int status = 0;
  while (waitpid(pid, &status, WNOHANG) == 0) {
    if (std::chrono::steady_clock::now() > deadline) {
      kill(pid, SIGKILL);
      waitpid(pid, &status, 0);
      return -1000;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return WIFEXITED(status) ? WEXITSTATUS(status) : -WTERMSIG(status);
}

// After the runner is gone: none of its children may be left; leftovers are killed
// (by pid) so that a failing test does not leave them running either.
void ExpectNoneLeft(const std::vector<ProcInfo>& children) {
  for (const auto& c : children) {
    const bool running = StillRunning(c.pid, c.comm);
    EXPECT_FALSE(running) << c.comm << " (pid " << c.pid << ") outlived the runner";
    if (running) kill(c.pid, SIGKILL);
  }
}

bool ShmLeftBy(pid_t runner) {
  const std::string prefix = "stride-" + std::to_string(runner) + "-";
  for (const auto& entry : fs::directory_iterator("/dev/shm")) {
    if (entry.path().filename().string().rfind(prefix, 0) == 0) return true;
  }
  return false;
}

TEST(Interrupt, SigtermStopsBothChildrenControllerFirstAndMarksTheRunInterrupted) {
  const std::string dir = testing::ScratchDir();
  // real time and 30 s long: it is still running when the signal comes
  const std::string scenario = ShortStand(dir, "stand_long", 30.0, "sim:\n  mode: realtime\n");
  const std::string run = dir + "/results/stand_long/run";
  const pid_t runner = StartStride({"run", scenario, "--results", dir + "/results", "--run", "run"}, dir + "/out.txt");
  const auto children = WaitForRunning(runner, run + "/sim_log.csv");
  ASSERT_EQ(children.size(), 2u) << testing::ReadFile(dir + "/out.txt");
  for (const auto& c : children) EXPECT_EQ(c.pgrp, c.pid) << c.comm << " runs in its own process group";
  kill(runner, SIGTERM);
  EXPECT_EQ(WaitExit(runner, 60.0), 128 + SIGTERM) << testing::ReadFile(dir + "/out.txt");
  ExpectNoneLeft(children);
  EXPECT_FALSE(ShmLeftBy(runner));
  ASSERT_TRUE(fs::exists(run + "/metrics.json")) << testing::ReadFile(dir + "/out.txt");
  nlohmann::json m = common::ReadJsonFile(run + "/metrics.json");
  EXPECT_TRUE(m["interrupted"].get<bool>());
  EXPECT_EQ(m["interrupt_signal"].get<std::string>(), "SIGTERM");
  EXPECT_FALSE(m["passed"].get<bool>());
  EXPECT_NE(m["problem"].get<std::string>().find("interrupted by SIGTERM"), std::string::npos) << m["problem"];
  // the controller was asked first and left the drives damping
  const std::string controller_log = testing::ReadFile(run + "/controller.log");
  EXPECT_NE(controller_log.find("SIGTERM: safe damping command sent"), std::string::npos) << controller_log;
  EXPECT_EQ(m["controller_exit_code"].get<int>(), 0);
}

TEST(Interrupt, SigintStopsABatchAndStartsNoFurtherRun) {
  const std::string dir = testing::ScratchDir();
  std::vector<std::string> args = {"batch"};
  for (const char* name : {"long_a", "long_b", "long_c"}) {
    args.push_back(ShortStand(dir, name, 30.0, "sim:\n  mode: realtime\n"));
  }
  args.insert(args.end(), {"--jobs", "1", "--results", dir + "/results", "--name", "nightly"});
  const std::string batch = dir + "/results/batch/nightly";
  const pid_t runner = StartStride(args, dir + "/out.txt");
  const auto children = WaitForRunning(runner, batch + "/long_a/run/sim_log.csv");
  ASSERT_EQ(children.size(), 2u) << testing::ReadFile(dir + "/out.txt");
  kill(runner, SIGINT);
  EXPECT_EQ(WaitExit(runner, 60.0), 128 + SIGINT) << testing::ReadFile(dir + "/out.txt");
  ExpectNoneLeft(children);
  ASSERT_TRUE(fs::exists(batch + "/summary.json")) << testing::ReadFile(dir + "/out.txt");
  nlohmann::json summary = common::ReadJsonFile(batch + "/summary.json");
  EXPECT_TRUE(summary["interrupted"].get<bool>());
  EXPECT_EQ(summary["passed"].get<int>(), 0);
  ASSERT_EQ(summary["rows"].size(), 3u);
  EXPECT_NE(summary["rows"][0]["failure"].get<std::string>().find("interrupted by SIGINT"), std::string::npos);
  EXPECT_NE(summary["rows"][2]["failure"].get<std::string>().find("not run"), std::string::npos);
  EXPECT_TRUE(common::ReadJsonFile(batch + "/long_a/run/metrics.json")["interrupted"].get<bool>());
  EXPECT_FALSE(fs::exists(batch + "/long_b")) << "no run starts after the signal";
  EXPECT_FALSE(fs::exists(batch + "/long_c"));
}

// --- injected faults ---

TEST(Faults, AnInjectedKillIsReportedAsInjectedAndTheDampedRobotIsScored) {
  const std::string dir = testing::ScratchDir();
  // default after_controller_loss_s: the damped robot is simulated long enough to be scored
  const std::string scenario = ShortStand(dir, "kill_controller", 6.0,
                                          "faults:\n  kill_controller_at_s: 1.0\nsim:\n  controller_timeout_s: 0.5\n");
  EXPECT_EQ(Stride(dir, "run " + scenario + " --results " + dir + "/results --run run"), 1);
  const std::string run = dir + "/results/kill_controller/run";
  nlohmann::json m = common::ReadJsonFile(run + "/metrics.json");
  const std::string problem = m["problem"].get<std::string>();
  EXPECT_EQ(problem.find("crashed"), std::string::npos) << problem;
  EXPECT_NE(problem.find("stride-controller killed by the injected fault faults.kill_controller_at_s"),
            std::string::npos)
      << problem;
  ASSERT_EQ(m["injected_faults"].size(), 1u);
  EXPECT_EQ(m["injected_faults"][0]["fault"].get<std::string>(), "faults.kill_controller_at_s");
  EXPECT_EQ(m["injected_faults"][0]["process"].get<std::string>(), "stride-controller");
  EXPECT_GE(m["injected_faults"][0]["at_s"].get<double>(), 1.0);
  nlohmann::json sim = common::ReadJsonFile(run + "/sim_summary.json");
  const double lost_at = sim["controller_lost_at_s"].get<double>();
  ASSERT_GT(lost_at, 0.99);
  EXPECT_GE(m["simulated_s"].get<double>(), lost_at + 2.0 - 0.01) << "2 s under damping are simulated and scored";
  // half stood up and then damped, the robot sinks below the fall height: scored (with
  // the old 0.1 s it still stood at 0.256 m when the log ended)
  EXPECT_FALSE(m["checks"]["min_base_height"]["passed"].get<bool>()) << m["min_base_height_m"];
  EXPECT_FALSE(m["passed"].get<bool>());
}

}  // namespace
}  // namespace stride
