// For tests that run the real executables: run options pointing at this build and the
// source tree, and variants of the shipped scenarios written to a scratch folder.
#pragma once

#include <sys/wait.h>

#include <gtest/gtest.h>

#include <cstdlib>
#include <fstream>
#include <string>
#include <utility>
#include <vector>

#include "test_support/test_paths.h"
#include "tools/runner/scenario_runner.h"

namespace stride::testing {

inline runner::RunOptions BuildRunOptions(const std::string& results_dir, const std::string& run_name = "run") {
  runner::RunOptions o;
  o.results_dir = results_dir;
  o.run_name = run_name;
  o.bin_dir = std::string(STRIDE_BINARY_DIR) + "/bin";
  o.source_dir = STRIDE_SOURCE_DIR;
  return o;
}

// A copy of the shipped `scenario` (path relative to the source root) with each `from`
// replaced by its `to` (a `from` that does not occur fails the test) and `extra`
// appended, written to <dir>/<name>.yaml (the scenario's name is then `name`).
inline std::string WriteScenarioVariant(const std::string& dir, const std::string& scenario, const std::string& name,
                                        const std::vector<std::pair<std::string, std::string>>& replacements,
                                        const std::string& extra = "") {
  std::string text = ReadFile(SourcePath(scenario));
  for (const auto& [from, to] : replacements) {
    const auto at = text.find(from);
    if (at == std::string::npos) {
      ADD_FAILURE() << scenario << " has no '" << from << "' to replace";
      continue;
    }
    text.replace(at, from.size(), to);
  }
  const std::string path = dir + "/" + name + ".yaml";
  std::ofstream(path) << text << extra;
  return path;
}

// stand.yaml shortened to `duration_s`, under `name`, with `extra` appended
inline std::string ShortStand(const std::string& dir, const std::string& name, double duration_s,
                              const std::string& extra = "") {
  return WriteScenarioVariant(dir, "scenarios/stand.yaml", name,
                              {{"duration_s: 10.0", "duration_s: " + std::to_string(duration_s)}}, extra);
}

// Runs `stride <args>` to the end with its output in <dir>/out.txt; returns the exit code.
inline int Stride(const std::string& dir, const std::string& args) {
  const std::string command = BinPath("stride") + " " + args + " > " + dir + "/out.txt 2>&1";
  const int status = std::system(command.c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

// The robot time t [s] of a `status` reply of the command socket, or -1.
inline double StatusTime(const std::string& status) {
  const auto at = status.find(" t=");
  if (at == std::string::npos) return -1.0;
  const char* start = status.c_str() + at + 3;
  char* end = nullptr;
  const double t = std::strtod(start, &end);
  return end == start ? -1.0 : t;
}

// Runs `scenario` twice (runs "a" and "b" under `results_dir`) and checks that lock-step
// gives the same simulator log byte for byte; returns run "a".
inline runner::RunOutcome ExpectBitIdenticalRuns(const scenario::Scenario& scenario, const std::string& results_dir) {
  runner::RunOptions o = BuildRunOptions(results_dir, "a");
  const runner::RunOutcome a = runner::RunScenario(scenario, o);
  o.run_name = "b";
  const runner::RunOutcome b = runner::RunScenario(scenario, o);
  EXPECT_TRUE(a.problem.empty()) << a.problem;
  EXPECT_TRUE(b.problem.empty()) << b.problem;
  const std::string log_a = ReadFile(a.run_dir + "/sim_log.csv");
  EXPECT_GT(log_a.size(), 100000u);
  EXPECT_EQ(log_a, ReadFile(b.run_dir + "/sim_log.csv"));
  return a;
}

}  // namespace stride::testing
