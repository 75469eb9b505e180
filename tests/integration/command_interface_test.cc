// The local operator command interface end to end: `stride run` of a short real-time
// operator scenario with --command-socket, driven live with `stride cmd` (walk trot
// 0.3 m/s, then stand); the simulator's log must show the base walking forward by a
// plausible distance and then stopping. A flood ending in stand stops the robot while
// idle clients hold every slot. Also: a socket in use is refused (exit 2).
#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <csignal>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <future>
#include <sstream>
#include <thread>
#include <vector>

#include "command/command_client.h"
#include "common/json_file.h"
#include "test_support/scenario_files.h"
#include "test_support/test_paths.h"
#include "tools/runner/metrics.h"
#include "tools/runner/scenario_runner.h"

namespace stride::runner {
namespace {

using Clock = std::chrono::steady_clock;

// runs a command line; returns its exit code and fills `output` (stdout + stderr)
int Shell(const std::string& command, std::string& output) {
  FILE* pipe = popen((command + " 2>&1").c_str(), "r");
  char buf[512];
  output.clear();
  while (fgets(buf, sizeof(buf), pipe)) output += buf;
  return WEXITSTATUS(pclose(pipe));
}

int StrideCmd(const std::string& socket, const std::string& words, std::string& output) {
  return Shell(testing::BinPath("stride") + " cmd --socket " + socket + " " + words, output);
}

using testing::StatusTime;

// status replies until one contains `part` (or the wall-clock timeout)
std::string WaitForStatus(const std::string& socket, const std::string& part, double timeout_s) {
  const auto end = Clock::now() + std::chrono::duration<double>(timeout_s);
  std::string last;
  while (Clock::now() < end) {
    const auto r = command::SendCommand(socket, "status", 1.0);
    if (r.status == command::CommandReply::Status::kOk) {
      last = r.text;
      if (last.find(part) != std::string::npos) return last;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  ADD_FAILURE() << "no status with '" << part << "' within " << timeout_s << " s; last: " << last;
  return last;
}

// base x position [m] at the first logged time >= t
struct Log {
  std::vector<double> t, x;
  double XAt(double time) const {
    for (size_t i = 0; i < t.size(); ++i) {
      if (t[i] >= time) return x[i];
    }
    return x.empty() ? 0.0 : x.back();
  }
};

Log ReadLog(const std::string& path) {
  Log log;
  std::ifstream in(path);
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line.rfind("t,px,", 0), 0u) << line;
  while (std::getline(in, line)) {
    std::stringstream s(line);
    std::string t, px;
    std::getline(s, t, ',');
    std::getline(s, px, ',');
    log.t.push_back(std::stod(t));
    log.x.push_back(std::stod(px));
  }
  return log;
}

TEST(CommandInterfaceScenario, LiveWalkMovesTheRobotAndStandStopsIt) {
  const std::string dir = testing::ScratchDir();
  const std::string socket = testing::SocketPath();
  const auto sc = scenario::LoadScenario(testing::WriteScenarioVariant(dir, "scenarios/operator.yaml", "operator_short",
                                                                       {{"duration_s: 600.0", "duration_s: 15.0"}}));
  ASSERT_EQ(sc.sim.mode, hal::SyncMode::kRealtime);
  RunOptions o = testing::BuildRunOptions(dir + "/results");
  o.command_socket = socket;
  o.hang_timeout_s = 60.0;
  auto run = std::async(std::launch::async, [&] { return RunScenario(sc, o); });

  // the robot stands up and waits for the operator
  std::string status = WaitForStatus(socket, "stage=locomotion", 30.0);
  EXPECT_NE(status.find("command=stand"), std::string::npos) << status;
  EXPECT_NE(status.find("mode=stand"), std::string::npos) << status;

  std::string out;
  EXPECT_EQ(StrideCmd(socket, "walk gallop", out), 1) << out;
  EXPECT_NE(out.find("error: unknown gait 'gallop' (known: trot,"), std::string::npos) << out;
  EXPECT_EQ(StrideCmd(socket, "velocity -0.9 0 0", out), 1) << out;  // a negative number reaches the parser
  EXPECT_NE(out.find("vx = -0.9 m/s is beyond the limit +-0.6 m/s"), std::string::npos) << out;
  EXPECT_EQ(StrideCmd(socket, "velocity 0.2 0 0", out), 1) << out;
  EXPECT_NE(out.find("commanded to stand"), std::string::npos) << out;

  ASSERT_EQ(StrideCmd(socket, "walk trot 0.3 0 0", out), 0) << out;
  EXPECT_EQ(out, "ok walk trot 0.300 0.000 0.000\n");
  const double t_walk = StatusTime(WaitForStatus(socket, "source=live", 2.0));
  status = WaitForStatus(socket, "ramped=0.300,0.000,0.000", 5.0);
  EXPECT_NE(status.find("mode=walk"), std::string::npos) << status;
  std::this_thread::sleep_for(std::chrono::seconds(4));
  status = WaitForStatus(socket, "mode=walk", 1.0);
  ASSERT_EQ(StrideCmd(socket, "stand", out), 0) << out;
  EXPECT_EQ(out, "ok stand\n");
  const double t_stand = StatusTime(WaitForStatus(socket, "command=stand", 2.0));
  const double t_stopped = StatusTime(WaitForStatus(socket, "mode=stand", 5.0));
  EXPECT_NE(status.find("safety=ok"), std::string::npos) << status;

  const RunOutcome outcome = run.get();
  EXPECT_TRUE(outcome.problem.empty()) << outcome.problem;
  const auto m = ComputeMetrics(sc, outcome);
  for (const auto& c : m.checks) EXPECT_TRUE(c.passed) << c.name << " = " << c.value << " (limit " << c.limit << ")";
  EXPECT_TRUE(m.passed);

  // the controller has gone: its socket with it, and the client says so
  EXPECT_FALSE(std::filesystem::exists(socket));
  EXPECT_EQ(StrideCmd(socket, "status", out), 2) << out;
  EXPECT_NE(out.find("no controller listens on " + socket), std::string::npos) << out;

  // walked forward at about 0.3 m/s (0.6 s ramp at 0.5 m/s^2), then stopped
  ASSERT_GT(t_walk, 0.0);
  ASSERT_GT(t_stand, t_walk + 3.0);
  ASSERT_GT(t_stopped, t_stand);
  const Log log = ReadLog(outcome.run_dir + "/sim_log.csv");
  const double walked = log.XAt(t_stand) - log.XAt(t_walk);
  const double expected = 0.3 * (t_stand - t_walk - 0.3);
  EXPECT_GT(walked, 0.6 * expected) << "t_walk " << t_walk << " t_stand " << t_stand;
  EXPECT_LT(walked, 1.4 * expected) << "t_walk " << t_walk << " t_stand " << t_stand;
  ASSERT_LT(t_stopped + 1.0, log.t.back());
  EXPECT_LT(std::abs(log.x.back() - log.XAt(t_stopped + 0.5)), 0.03) << "the base kept moving after the stop";
  EXPECT_LT(log.XAt(t_stopped) - log.XAt(t_stand), 0.3) << "stopping took too far";

  nlohmann::json c = common::ReadJsonFile(outcome.run_dir + "/controller_summary.json");
  EXPECT_EQ(c["live_commands_applied"].get<int>(), 2);
  EXPECT_EQ(c["socket_commands_rejected"].get<int>(), 3);
  EXPECT_EQ(c["gait_mode_at_end"].get<std::string>(), "stand");
}

int ConnectRaw(const std::string& path) {
  const int fd = ::socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0);
  sockaddr_un addr{};
  addr.sun_family = AF_UNIX;
  std::strcpy(addr.sun_path, path.c_str());
  EXPECT_EQ(connect(fd, reinterpret_cast<sockaddr*>(&addr), sizeof(addr)), 0) << std::strerror(errno);
  return fd;
}

// Defect 4 of issue 10 end to end: eight idle clients hold every slot and a client floods
// the walking robot with velocity lines that end in `stand`, never reading a reply. The
// robot stops, the operator's `status` still gets through, and the summary counts it all.
TEST(CommandInterfaceScenario, AFloodEndingInStandStopsTheRobotWhileIdleClientsHoldTheSlots) {
  const std::string dir = testing::ScratchDir();
  const std::string socket = testing::SocketPath();
  const auto sc = scenario::LoadScenario(testing::WriteScenarioVariant(dir, "scenarios/operator.yaml", "operator_flood",
                                                                       {{"duration_s: 600.0", "duration_s: 20.0"}}));
  RunOptions o = testing::BuildRunOptions(dir + "/results");
  o.command_socket = socket;
  o.hang_timeout_s = 90.0;
  auto run = std::async(std::launch::async, [&] { return RunScenario(sc, o); });
  WaitForStatus(socket, "stage=locomotion", 30.0);
  ASSERT_EQ(command::SendCommand(socket, "walk trot 0.3 0 0").status, command::CommandReply::Status::kOk);
  WaitForStatus(socket, "mode=walk", 5.0);

  std::vector<int> idle;
  for (int i = 0; i < 8; ++i) idle.push_back(ConnectRaw(socket));
  constexpr int kLines = 10000;
  std::string flood;
  for (int i = 0; i < kLines - 1; ++i) flood += i % 2 ? "velocity 0.3 0 0\n" : "velocity 0.2 0 0.1\n";
  flood += "stand\n";
  const int flooder = ConnectRaw(socket);
  std::thread writer([&] {
    for (size_t sent = 0; sent < flood.size();) {
      const ssize_t n = send(flooder, flood.data() + sent, flood.size() - sent, MSG_NOSIGNAL);
      if (n <= 0) break;
      sent += static_cast<size_t>(n);
    }
  });
  // throttled to max_lines_per_s (2000): about 5 s; the operator is answered meanwhile
  const std::string status = WaitForStatus(socket, "command=stand", 20.0);
  writer.join();
  EXPECT_NE(status.find("source=live"), std::string::npos) << status;
  WaitForStatus(socket, "mode=stand", 5.0);
  for (int fd : idle) close(fd);
  close(flooder);

  const RunOutcome outcome = run.get();
  EXPECT_TRUE(outcome.problem.empty()) << outcome.problem;
  const auto m = ComputeMetrics(sc, outcome);
  for (const auto& c : m.checks) EXPECT_TRUE(c.passed) << c.name << " = " << c.value << " (limit " << c.limit << ")";
  nlohmann::json c = common::ReadJsonFile(outcome.run_dir + "/controller_summary.json");
  EXPECT_EQ(c["gait_mode_at_end"].get<std::string>(), "stand");
  EXPECT_GE(c["socket_commands_accepted"].get<int>(), kLines + 1);
  EXPECT_EQ(c["socket_commands_rejected"].get<int>(), 0);
  EXPECT_GT(c["socket_replies_dropped"].get<int>(), 0);
  EXPECT_GE(c["socket_clients_throttled"].get<int>(), 1);
  EXPECT_GE(c["socket_clients_evicted"].get<int>(), 1);
  EXPECT_EQ(c["hal_link_errors"].get<int>(), 0);
}

// pid of the process whose command line contains `needle` (and `name`), or -1
pid_t FindProcess(const std::string& name, const std::string& needle) {
  for (const auto& entry : std::filesystem::directory_iterator("/proc")) {
    const std::string pid = entry.path().filename().string();
    if (pid.find_first_not_of("0123456789") != std::string::npos) continue;
    std::string cmdline = testing::ReadFile(entry.path().string() + "/cmdline");
    std::replace(cmdline.begin(), cmdline.end(), '\0', ' ');
    if (cmdline.find(name) != std::string::npos && cmdline.find(needle) != std::string::npos) {
      return static_cast<pid_t>(std::stol(pid));
    }
  }
  return -1;
}

TEST(CommandInterfaceScenario, SigtermStopsTheControllerWithADampingCommand) {
  const std::string dir = testing::ScratchDir();
  const std::string socket = testing::SocketPath();
  const auto sc = scenario::LoadScenario(testing::WriteScenarioVariant(dir, "scenarios/operator.yaml", "operator_stop",
                                                                       {{"duration_s: 600.0", "duration_s: 30.0"}}));
  RunOptions o = testing::BuildRunOptions(dir + "/results");
  o.command_socket = socket;
  o.hang_timeout_s = 60.0;
  auto run = std::async(std::launch::async, [&] { return RunScenario(sc, o); });
  WaitForStatus(socket, "stage=locomotion", 30.0);
  std::string out;
  ASSERT_EQ(StrideCmd(socket, "walk trot 0.2 0 0", out), 0) << out;
  WaitForStatus(socket, "mode=walk", 5.0);
  const pid_t controller = FindProcess("stride-controller", socket);
  ASSERT_GT(controller, 0);
  ASSERT_EQ(kill(controller, SIGTERM), 0);

  const RunOutcome outcome = run.get();
  // the controller ended by itself, normally; the simulator then lost it (as it must)
  EXPECT_TRUE(outcome.controller.exited()) << outcome.problem;
  EXPECT_EQ(outcome.controller.exit_code, 0) << outcome.problem;
  EXPECT_FALSE(outcome.controller.killed_by_runner);
  nlohmann::json c = common::ReadJsonFile(outcome.run_dir + "/controller_summary.json");
  EXPECT_EQ(c["exit_reason"].get<std::string>(), "sigterm");
  EXPECT_FALSE(c["safety_latched"].get<bool>());
  EXPECT_NE(testing::ReadFile(outcome.run_dir + "/controller.log").find("SIGTERM: safe damping command sent"),
            std::string::npos);
  EXPECT_FALSE(std::filesystem::exists(socket)) << "the socket is removed on a signal stop too";
  nlohmann::json s = common::ReadJsonFile(outcome.run_dir + "/sim_summary.json");
  EXPECT_EQ(s["status"].get<std::string>(), "controller_lost");
  // the last command the simulator applied, before its watchdog took over, was the damping
  // command: every joint's torque is -kd qd (safety.kd_damping 2 N m s/rad), not the tens of
  // N m of standing or walking. The log's tau is the period's mean over its physics
  // substeps and qd is sampled at the period's end, so tau lies between -kd qd at the
  // period's start (the previous row) and at its end.
  const Series log = ReadCsv(outcome.run_dir + "/sim_log.csv");
  const int seq = log.Column("command_seq"), age = log.Column("command_age"), watchdog = log.Column("watchdog_joints");
  const double last_seq = log.rows.back()[seq];
  int damped_rows = 0;
  for (size_t i = 1; i < log.rows.size(); ++i) {
    const auto& row = log.rows[i];
    if (row[seq] != last_seq || row[age] >= 0.01 || row[watchdog] > 0) continue;
    for (const char* leg : {"LF", "RF", "LH", "RH"}) {
      for (const char* joint : {"HAA", "HFE", "KFE"}) {
        const std::string name = std::string(leg) + "_" + joint;
        const int qd_column = log.Column("qd_" + name);
        const double tau = row[log.Column("tau_" + name)];
        const double at_start = -2.0 * log.rows[i - 1][qd_column], at_end = -2.0 * row[qd_column];
        const double slack = 0.05 + 0.05 * std::abs(tau);
        EXPECT_GE(tau, std::min(at_start, at_end) - slack) << name << " at t = " << row[0];
        EXPECT_LE(tau, std::max(at_start, at_end) + slack) << name << " at t = " << row[0];
      }
    }
    ++damped_rows;
  }
  EXPECT_GE(damped_rows, 1) << "no state under the final (damping) command was logged";
}

TEST(CommandInterfaceScenario, SocketInUseIsRefusedWithExitCode2) {
  const std::string dir = testing::ScratchDir();
  const std::string socket = testing::SocketPath();
  // somebody listens on it
  const int fd = ::socket(AF_UNIX, SOCK_STREAM, 0);
  sockaddr_un addr{};
  addr.sun_family = AF_UNIX;
  std::strcpy(addr.sun_path, socket.c_str());
  ASSERT_EQ(bind(fd, reinterpret_cast<sockaddr*>(&addr), sizeof(addr)), 0);
  ASSERT_EQ(listen(fd, 1), 0);
  std::string out;
  EXPECT_EQ(Shell(testing::BinPath("stride-controller") + " --config " +
                      testing::SourcePath("config/controller/default.yaml") + " --root " + STRIDE_SOURCE_DIR +
                      " --hal sim --shm /stride-command-test-none --command-socket " + socket,
                  out),
            2)
      << out;
  EXPECT_NE(out.find("'" + socket + "' is in use"), std::string::npos) << out;
  EXPECT_EQ(Shell(testing::BinPath("stride") + " run " + testing::SourcePath("scenarios/operator.yaml") +
                      " --results " + dir + "/results --command-socket " + socket,
                  out),
            2)
      << out;
  EXPECT_NE(out.find("command socket " + socket + " is in use"), std::string::npos) << out;
  EXPECT_FALSE(std::filesystem::exists(dir + "/results"));
  EXPECT_TRUE(std::filesystem::exists(socket)) << "the listener's socket was removed";
  close(fd);
  std::filesystem::remove(socket);
}

}  // namespace
}  // namespace stride::runner
