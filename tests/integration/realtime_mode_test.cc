// stride-controller's real-time options end to end, through the real executables:
// - a short real-time stand against stride-sim with --rt-priority, --cpu and
//   --lock-memory: the operator's `status` and controller_summary.json report the tick
//   period and latency statistics with a sane structure (count > 0, median <= p99 <=
//   max; not their values: the machine is shared), and the kernel (/proc/<pid>/task)
//   shows the control thread SCHED_FIFO on its CPU and every other thread SCHED_OTHER
//   off it (needs root or CAP_SYS_NICE: skipped, and said why, without);
// - options that cannot be had end the controller with exit 2 and a message naming the
//   option, the capability and the limit, before it connects to anything.
#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "command/command_client.h"
#include "common/json_file.h"
#include "hal/shm_transport.h"
#include "scenarios/parser/scenario.h"
#include "terrain_scenes/scene_generator.h"
#include "test_support/child_process.h"
#include "test_support/scenario_files.h"
#include "test_support/test_paths.h"

namespace stride {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

using stride::testing::Spawn;
using stride::testing::WaitFor;

// runs a shell command line; its exit code and output (stdout + stderr)
int Shell(const std::string& command, std::string& output) {
  FILE* pipe = popen((command + " 2>&1").c_str(), "r");
  char buf[512];
  output.clear();
  while (fgets(buf, sizeof(buf), pipe)) output += buf;
  return WEXITSTATUS(pclose(pipe));
}

// "key=value" words of a status line
std::map<std::string, std::string> StatusFields(const std::string& line) {
  std::map<std::string, std::string> fields;
  std::istringstream words(line);
  for (std::string word; words >> word;) {
    if (const auto eq = word.find('='); eq != std::string::npos) fields[word.substr(0, eq)] = word.substr(eq + 1);
  }
  return fields;
}

// one thread of a process as the kernel reports it (/proc/<pid>/task/<tid>)
struct TaskView {
  int policy = -1, rt_priority = -1;
  std::string cpus;
};
std::vector<TaskView> Threads(pid_t pid) {
  std::vector<TaskView> threads;
  for (const auto& task : fs::directory_iterator("/proc/" + std::to_string(pid) + "/task")) {
    TaskView view;
    const std::string stat = testing::ReadFile((task.path() / "stat").string());
    if (stat.empty()) continue;
    std::istringstream fields(stat.substr(stat.rfind(')') + 2));
    std::string field;
    for (int n = 3; fields >> field; ++n) {
      if (n == 40) view.rt_priority = std::stoi(field);
      if (n == 41) view.policy = std::stoi(field);
    }
    std::ifstream status(task.path() / "status");
    for (std::string line; std::getline(status, line);) {
      if (line.rfind("Cpus_allowed_list:", 0) == 0) view.cpus = line.substr(line.find_first_not_of(" \t", 18));
    }
    threads.push_back(view);
  }
  return threads;
}

std::string CpuListOf(const cpu_set_t& cpus) {
  std::string out;
  for (int cpu = 0; cpu < CPU_SETSIZE; ++cpu) {
    if (!CPU_ISSET(cpu, &cpus)) continue;
    int last = cpu;
    while (last + 1 < CPU_SETSIZE && CPU_ISSET(last + 1, &cpus)) ++last;
    out += (out.empty() ? "" : ",") + std::to_string(cpu) + (last > cpu ? "-" + std::to_string(last) : "");
    cpu = last;
  }
  return out;
}

void ExpectSaneStatistics(const nlohmann::json& s, const std::string& what) {
  ASSERT_TRUE(s.is_object()) << what;
  EXPECT_GT(s["count"].get<double>(), 0) << what;
  EXPECT_GE(s["median"].get<double>(), 0.0) << what;
  EXPECT_LE(s["median"].get<double>(), s["p99"].get<double>()) << what;
  EXPECT_LE(s["p99"].get<double>(), s["max"].get<double>()) << what;
}

TEST(RealtimeMode, ReportsTickStatisticsAndRunsTheControlThreadAsAsked) {
  if (geteuid() != 0) GTEST_SKIP() << "needs root (SCHED_FIFO via CAP_SYS_NICE, --lock-memory via CAP_IPC_LOCK)";
  const std::string dir = testing::ScratchDir();
  const std::string path = testing::ShortStand(dir, "stand_realtime", 5.0, "sim:\n  mode: realtime\n");
  const auto scenario = scenario::LoadScenario(path);
  const std::string run = dir + "/run";
  fs::create_directories(run);
  const std::string scene = scenes::WriteScene(scenario.scene, run, testing::SourcePath("models/anymal/anymal.xml"));
  const std::string shm = hal::MakeShmName();
  const std::string socket = testing::SocketPath();
  cpu_set_t allowed;
  sched_getaffinity(0, sizeof(allowed), &allowed);
  int control_cpu = -1;  // the last allowed CPU
  for (int cpu = 0; cpu < CPU_SETSIZE; ++cpu) {
    if (CPU_ISSET(cpu, &allowed)) control_cpu = cpu;
  }
  cpu_set_t others = allowed;
  CPU_CLR(control_cpu, &others);
  const std::string other_cpus = CPU_COUNT(&others) > 0 ? CpuListOf(others) : CpuListOf(allowed);

  const pid_t sim =
      Spawn({testing::BinPath("stride-sim"), "--scenario", path, "--scene", scene, "--shm", shm, "--out", run},
            run + "/sim.log");
  const pid_t controller =
      Spawn({testing::BinPath("stride-controller"), "--config", testing::SourcePath("config/controller/default.yaml"),
             "--hal", "sim", "--shm", shm, "--out", run, "--root", STRIDE_SOURCE_DIR, "--command-socket", socket,
             "--rt-priority", "10", "--cpu", std::to_string(control_cpu), "--lock-memory"},
            run + "/controller.log");

  // the operator's view while it runs: a status with paced ticks counted
  std::map<std::string, std::string> status;
  std::vector<TaskView> threads;
  const auto give_up = Clock::now() + std::chrono::seconds(30);
  while (Clock::now() < give_up) {
    const auto reply = command::SendCommand(socket, "status", 1.0);
    if (reply.status == command::CommandReply::Status::kOk) {
      status = StatusFields(reply.text);
      if (status.count("latency_max_us") && std::stod(status["periods"]) > 100) {
        threads = Threads(controller);
        break;
      }
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  const int sim_exit = WaitFor(sim, 60.0);
  const int controller_exit = WaitFor(controller, 20.0);
  EXPECT_EQ(sim_exit, 0) << testing::ReadFile(run + "/sim.log");
  EXPECT_EQ(controller_exit, 0) << testing::ReadFile(run + "/controller.log");

  ASSERT_TRUE(status.count("latency_max_us"))
      << "no status with the loop's timing; log: " << testing::ReadFile(run + "/controller.log");
  EXPECT_EQ(status["pacing"], "clock");
  for (const std::string what : {"period", "latency", "read"}) {
    const double median = std::stod(status[what + "_median_us"]), p99 = std::stod(status[what + "_p99_us"]),
                 max = std::stod(status[what + "_max_us"]);
    EXPECT_GE(median, 0.0) << what;
    EXPECT_LE(median, p99) << what;
    EXPECT_LE(p99, max) << what;
  }
  EXPECT_TRUE(status.count("pacing_overruns"));
  EXPECT_EQ(status["sched"], "SCHED_FIFO:10");
  EXPECT_EQ(status["cpus"], std::to_string(control_cpu));

  // the kernel's view: one SCHED_FIFO thread at 10 on its CPU, every other SCHED_OTHER off it
  int fifo = 0;
  for (const TaskView& t : threads) {
    if (t.policy == SCHED_FIFO) {
      ++fifo;
      EXPECT_EQ(t.rt_priority, 10);
      EXPECT_EQ(t.cpus, std::to_string(control_cpu));
    } else {
      EXPECT_EQ(t.policy, SCHED_OTHER);
      EXPECT_EQ(t.cpus, other_cpus);
    }
  }
  EXPECT_EQ(fifo, 1) << "threads: " << threads.size();
  EXPECT_GE(threads.size(), 3u) << "the control, planner, perception and command threads";

  const nlohmann::json summary = common::ReadJsonFile(run + "/controller_summary.json");
  EXPECT_EQ(summary["tick_pacing"].get<std::string>(), "clock");
  ExpectSaneStatistics(summary["tick_period_us"], "tick_period_us");
  ExpectSaneStatistics(summary["tick_latency_us"], "tick_latency_us");
  ExpectSaneStatistics(summary["tick_read_us"], "tick_read_us");
  EXPECT_GE(summary["pacing_overruns"].get<double>(), 0);
  EXPECT_EQ(summary["control_thread"]["policy"].get<std::string>(), "SCHED_FIFO");
  EXPECT_EQ(summary["control_thread"]["priority"].get<int>(), 10);
  EXPECT_EQ(summary["control_thread"]["cpus"], nlohmann::json::array({control_cpu}));
  EXPECT_GT(summary["locked_memory_kib"].get<double>(), 512) << "mlockall and the 512 KiB stack prefault";
  fs::remove(socket);
}

TEST(RealtimeMode, OptionsThatCannotBeHadExitTwoWithAMessage) {
  const std::string controller = testing::BinPath("stride-controller") + " --config " +
                                 testing::SourcePath("config/controller/default.yaml") +
                                 " --hal sim --shm /stride-test-not-there";
  std::string out;
  EXPECT_EQ(Shell(controller + " --rt-priority 0", out), 2);
  EXPECT_NE(out.find("--rt-priority 0: must be in [1, 98]"), std::string::npos) << out;
  EXPECT_EQ(Shell(controller + " --rt-priority 99", out), 2);
  EXPECT_NE(out.find("--rt-priority 99: must be in [1, 98]"), std::string::npos) << out;
  EXPECT_EQ(Shell(controller + " --rt-priority high", out), 2) << out;
  EXPECT_NE(out.find("--rt-priority"), std::string::npos) << out;
  EXPECT_EQ(Shell(controller + " --cpu 4096", out), 2);
  EXPECT_NE(out.find("--cpu 4096: not a CPU this process may run on"), std::string::npos) << out;
  // --check-config checks the values too
  EXPECT_EQ(Shell(controller + " --check-config --cpu -1", out), 2);
  EXPECT_NE(out.find("--cpu -1: not a CPU"), std::string::npos) << out;

  if (geteuid() != 0) {
    GTEST_SKIP() << "the missing-capability cases need root (setpriv drops capabilities of a root process)";
  }
  // without CAP_SYS_NICE and with RLIMIT_RTPRIO 0
  EXPECT_EQ(Shell("prlimit --rtprio=0:0 setpriv --bounding-set=-sys_nice " + controller + " --rt-priority 10", out), 2);
  for (const char* part : {"--rt-priority 10: SCHED_FIFO priority 10 for the control thread was refused",
                           "RLIMIT_RTPRIO >= 10", "LimitRTPRIO=10", "CAP_SYS_NICE"}) {
    EXPECT_NE(out.find(part), std::string::npos) << part << " not in: " << out;
  }
  // without CAP_IPC_LOCK and with a finite RLIMIT_MEMLOCK
  EXPECT_EQ(
      Shell("prlimit --memlock=65536:65536 setpriv --bounding-set=-ipc_lock " + controller + " --lock-memory", out), 2);
  for (const char* part : {"--lock-memory: RLIMIT_MEMLOCK is 64 KiB", "CAP_IPC_LOCK", "LimitMEMLOCK=infinity"}) {
    EXPECT_NE(out.find(part), std::string::npos) << part << " not in: " << out;
  }
  EXPECT_EQ(out.find("shared memory"), std::string::npos) << "refused before it connects: " << out;
}

}  // namespace
}  // namespace stride
