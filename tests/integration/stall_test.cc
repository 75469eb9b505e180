// A stalled controller in real time (SIGSTOP for 1 s, as a page fault storm, a debugger
// or an overloaded CPU would do it): the drives' watchdog damps and the robot sags. On
// resume the controller must latch the safe state instead of driving the stand gains
// and yanking the sagged robot up (issue 10, defect 3).
#include <signal.h>
#include <sys/types.h>

#include <gtest/gtest.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <future>
#include <sstream>
#include <thread>

#include "command/command_client.h"
#include "common/json_file.h"
#include "scenarios/parser/scenario.h"
#include "test_support/scenario_files.h"
#include "test_support/test_paths.h"
#include "tools/runner/scenario_runner.h"

namespace stride::runner {
namespace {

using Clock = std::chrono::steady_clock;

using testing::StatusTime;

std::string Status(const std::string& socket) {
  const auto r = command::SendCommand(socket, "status", 1.0);
  return r.status == command::CommandReply::Status::kOk ? r.text : "";
}

// the controller process serving `socket` (its command line names the socket)
pid_t FindController(const std::string& socket) {
  for (const auto& entry : std::filesystem::directory_iterator("/proc")) {
    const std::string name = entry.path().filename();
    if (name.find_first_not_of("0123456789") != std::string::npos) continue;
    std::ifstream in(entry.path() / "cmdline");
    std::string cmdline((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    if (cmdline.find("stride-controller") != std::string::npos && cmdline.find(socket) != std::string::npos) {
      return static_cast<pid_t>(std::stol(name));
    }
  }
  return -1;
}

struct Row {
  double t = 0, pz = 0, max_abs_tau = 0;
  int watchdog_joints = 0;
  long command_seq = 0;  // the sequence number of the controller's last command the sim applied
};

std::vector<Row> ReadLog(const std::string& path) {
  std::ifstream in(path);
  std::string line;
  std::getline(in, line);
  std::vector<std::string> names;
  {
    std::stringstream s(line);
    for (std::string n; std::getline(s, n, ',');) names.push_back(n);
  }
  std::vector<Row> rows;
  while (std::getline(in, line)) {
    std::stringstream s(line);
    Row r;
    size_t i = 0;
    for (std::string v; std::getline(s, v, ','); ++i) {
      const double x = std::stod(v);
      if (names[i] == "t") r.t = x;
      if (names[i] == "pz") r.pz = x;
      if (names[i].rfind("tau_", 0) == 0) r.max_abs_tau = std::max(r.max_abs_tau, std::abs(x));
      if (names[i] == "watchdog_joints") r.watchdog_joints = static_cast<int>(x);
      if (names[i] == "command_seq") r.command_seq = static_cast<long>(x);
    }
    rows.push_back(r);
  }
  return rows;
}

TEST(StallScenario, ResumeAfterAStallLatchesInsteadOfYankingTheRobotUp) {
  const std::string dir = testing::ScratchDir();
  const std::string socket = testing::SocketPath();
  const auto sc = scenario::LoadScenario(testing::WriteScenarioVariant(dir, "scenarios/operator.yaml", "stall",
                                                                       {{"duration_s: 600.0", "duration_s: 10.0"}}));
  ASSERT_EQ(sc.sim.mode, hal::SyncMode::kRealtime);
  RunOptions o = testing::BuildRunOptions(dir + "/results");
  o.command_socket = socket;
  o.hang_timeout_s = 60.0;
  auto run = std::async(std::launch::async, [&] { return RunScenario(sc, o); });

  // stood up (t >= 4 s of robot time), then stall the controller for 1 s
  const auto deadline = Clock::now() + std::chrono::seconds(40);
  std::string status;
  while (Clock::now() < deadline && StatusTime(status = Status(socket)) < 4.0) {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  ASSERT_GE(StatusTime(status), 4.0) << status;
  ASSERT_NE(status.find("safety=ok"), std::string::npos) << status;
  const pid_t controller = FindController(socket);
  ASSERT_GT(controller, 0);
  ASSERT_EQ(kill(controller, SIGSTOP), 0);
  std::this_thread::sleep_for(std::chrono::seconds(1));
  ASSERT_EQ(kill(controller, SIGCONT), 0);
  const RunOutcome outcome = run.get();

  // the controller latched on resume and said why
  nlohmann::json summary = common::ReadJsonFile(outcome.run_dir + "/controller_summary.json");
  EXPECT_TRUE(summary["safety_latched"].get<bool>());
  const std::string reason = summary["safety_reason"].get<std::string>();
  // whichever rule sees it first: the gap in the state stamps, the drives' damping, or
  // (when the stop fell between the state read and the command write) the 1 s tick
  EXPECT_TRUE(reason == "state_gap" || reason == "drives_damped" || reason == "deadline_overrun") << reason;
  EXPECT_GT(summary["max_state_gap_s"].get<double>(), 0.5);
  EXPECT_EQ(outcome.controller.exit_code, 4);  // the safety layer latched during the run

  // the log: the stall and what came after it. The stall is the longest stretch of sim rows
  // without a new controller command (the command sequence number stands still): the
  // controller's own record of it. Not "the last row with watchdog damping": on a loaded
  // machine the controller, which is not scheduled in real time there, also misses the
  // drives' watchdog (12.5 ms) now and then for a few ms before and after the stall, so the
  // last damped row can come seconds after the resume.
  const auto rows = ReadLog(outcome.run_dir + "/sim_log.csv");
  ASSERT_FALSE(rows.empty());
  size_t stall_begin = 0, stall_end = 0;  // first row of the stretch, first row after it
  for (size_t i = 0, begin = 0; i <= rows.size(); ++i) {
    if (i < rows.size() && rows[i].command_seq == rows[begin].command_seq) continue;
    if (i - begin > stall_end - stall_begin) {
      stall_begin = begin;
      stall_end = i;
    }
    begin = i;
  }
  ASSERT_LT(stall_end, rows.size()) << "no command after the longest stretch without one: the controller never resumed";
  const double stall_s = rows[stall_end].t - rows[stall_begin].t;
  EXPECT_GT(stall_s, 0.5) << "the controller was stopped for 1 s of wall time";
  EXPECT_GE(rows[stall_begin].t, 3.9)
      << "the longest stretch without commands is not the stall (the stop came at >= 4 s)";
  // the drives' watchdog damped through the stall (from its timeout on)
  EXPECT_EQ(rows[stall_end - 1].watchdog_joints, 12) << "the drives never damped: was the controller stopped?";
  ASSERT_LT(stall_end + 200, rows.size()) << "the run ended with the stall";
  const double sagged = rows[stall_end].pz;
  double highest_after = 0.0, max_tau_after = 0.0;
  for (size_t i = stall_end; i < rows.size(); ++i) {
    highest_after = std::max(highest_after, rows[i].pz);
    max_tau_after = std::max(max_tau_after, rows[i].max_abs_tau);
  }
  // before the fix: full PD at ~69 N m lifting the base back up from its sagged height
  EXPECT_LT(highest_after, sagged + 0.02) << "the base was lifted back up after the stall";
  EXPECT_LT(max_tau_after, 30.0) << "stand gains resumed after the stall";
}

}  // namespace
}  // namespace stride::runner
