// bench_realtime: tick period jitter of stride-controller in real-time mode, with and
// without the real-time options, on two backends:
// - sim: scenarios/stand.yaml with `sim: {mode: realtime}` (stride-sim and
//   stride-controller started directly, no video): the simulator (SCHED_OTHER) publishes
//   the states on its own clock, so its lateness shows in the latency too;
// - ethercat: the controller on a veth pair in a private network namespace against
//   stride-ethercat-emulator (13 emulated slaves at SCHED_FIFO 70, standing in for ESC
//   hardware, which answers within microseconds, in both runs), stopped with
//   SIGTERM after S seconds: the controller owns the cycle, as on the robot (the
//   emulator's plant does not move: the safety layer latches no_state_estimate and the
//   drives damp; the loop runs on).
// Each once plain and once with --rt-priority P --cpu C --lock-memory; printed from each
// controller_summary.json: the tick period (between wake-ups) and wake-up latency (median,
// p99, max; us, from the controller's fixed histograms: within 1.2 % above the exact order
// statistic), the ReadState time (median, p99: the wait for the simulator's state, or the
// bus round trip) and the pacing overruns, as a markdown table.
//
// Usage: bench_realtime [--seconds S (20)] [--priority P (80)] [--cpu C (the last CPU)]
//                       [--backend sim|ethercat|both (both)]
//                       [--load N (0): N busy threads at nice 0 compete for the CPUs]
// Needs root: the options (or CAP_SYS_NICE / RLIMIT_RTPRIO and CAP_IPC_LOCK /
// RLIMIT_MEMLOCK), and for ethercat unshare -n, ip link and raw sockets. Wall clock on
// whatever machine it runs on: the other processes share the cores.
#include <fcntl.h>
#include <sched.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <thread>
#include <vector>

#include "common/json_file.h"
#include "hal/shm_transport.h"
#include "scenarios/parser/scenario.h"
#include "terrain_scenes/scene_generator.h"
#include "tests/test_support/child_process.h"

namespace {

namespace fs = std::filesystem;

using stride::testing::Spawn;
using stride::testing::Wait;

double LoadAverage() {
  double load = 0.0;
  std::ifstream("/proc/loadavg") >> load;
  return load;
}

// one real-time stand; the controller's summary
nlohmann::json RunStand(const std::string& dir, double seconds, const std::vector<std::string>& options) {
  fs::remove_all(dir);
  fs::create_directories(dir);
  const std::string scenario_path = dir + "/stand_realtime.yaml";
  {
    std::ifstream in(std::string(STRIDE_SOURCE_DIR) + "/scenarios/stand.yaml");
    std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    text.replace(text.find("duration_s: 10.0"), 16, "duration_s: " + std::to_string(seconds));
    std::ofstream(scenario_path) << text << "sim:\n  mode: realtime\n";
  }
  const auto scenario = stride::scenario::LoadScenario(scenario_path);
  const std::string scene =
      stride::scenes::WriteScene(scenario.scene, dir, std::string(STRIDE_SOURCE_DIR) + "/models/anymal/anymal.xml");
  const std::string shm = stride::hal::MakeShmName();
  const std::string bin = std::string(STRIDE_BINARY_DIR) + "/bin/";
  const pid_t sim =
      Spawn({bin + "stride-sim", "--scenario", scenario_path, "--scene", scene, "--shm", shm, "--out", dir},
            dir + "/sim.log");
  std::vector<std::string> args = {bin + "stride-controller",
                                   "--config",
                                   std::string(STRIDE_SOURCE_DIR) + "/config/controller/default.yaml",
                                   "--hal",
                                   "sim",
                                   "--shm",
                                   shm,
                                   "--out",
                                   dir,
                                   "--root",
                                   STRIDE_SOURCE_DIR};
  args.insert(args.end(), options.begin(), options.end());
  const pid_t controller = Spawn(args, dir + "/controller.log");
  const int sim_exit = Wait(sim), controller_exit = Wait(controller);
  if (sim_exit != 0 || controller_exit != 0 || !fs::exists(dir + "/controller_summary.json")) {
    std::fprintf(stderr, "bench_realtime: run in %s failed (sim exit %d, controller exit %d): see its logs\n",
                 dir.c_str(), sim_exit, controller_exit);
    return {};
  }
  return stride::common::ReadJsonFile(dir + "/controller_summary.json");
}

// the controller over EtherCAT for `seconds` against the emulated bus; its summary
nlohmann::json RunEthercat(const std::string& dir, double seconds, const std::vector<std::string>& options) {
  fs::remove_all(dir);
  fs::create_directories(dir);
  const std::string bin = std::string(STRIDE_BINARY_DIR) + "/bin/";
  const std::string source = STRIDE_SOURCE_DIR;
  std::string controller = bin + "stride-controller --hal ethercat --interface ecm0 --bus-config " + source +
                           "/config/ethercat/anymal_bus.yaml --config " + source +
                           "/config/controller/default.yaml --root " + source + " --out " + dir;
  for (const auto& o : options) controller += " " + o;
  const std::string script = dir + "/bus.sh";
  std::ofstream(script) << "set -u\n"
                        << "ip link add ecm0 type veth peer name ecs0 && ip link set ecm0 up && ip link set ecs0 up "
                           "|| exit 78\n"
                        << "chrt -f 70 " << bin << "stride-ethercat-emulator --interface ecs0 2> " << dir
                        << "/emulator.log & e=$!\n"
                        << "sleep 0.3\n"
                        << controller << " > " << dir << "/controller.log 2>&1 & c=$!\n"
                        << "sleep " << seconds << "\n"
                        << "kill -TERM $c; wait $c\n"
                        << "kill -TERM $e; wait $e\n";
  const int code = std::system(("unshare -n bash " + script + " > " + dir + "/bus.log 2>&1").c_str());
  if (code != 0 || !fs::exists(dir + "/controller_summary.json")) {
    std::fprintf(stderr, "bench_realtime: the EtherCAT run in %s failed (exit %d): see its logs\n", dir.c_str(), code);
    return {};
  }
  return stride::common::ReadJsonFile(dir + "/controller_summary.json");
}

}  // namespace

int main(int argc, char** argv) {
  double seconds = 20.0;
  int priority = 80, load = 0, cpu = -1;
  std::string backend = "both";
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string key = argv[i];
    if (key == "--backend") backend = argv[i + 1];
    if (key == "--seconds") seconds = std::atof(argv[i + 1]);
    if (key == "--priority") priority = std::atoi(argv[i + 1]);
    if (key == "--cpu") cpu = std::atoi(argv[i + 1]);
    if (key == "--load") load = std::atoi(argv[i + 1]);
  }
  if (cpu < 0) {
    cpu_set_t allowed;
    sched_getaffinity(0, sizeof(allowed), &allowed);
    for (int c = 0; c < CPU_SETSIZE; ++c) {
      if (CPU_ISSET(c, &allowed)) cpu = c;
    }
  }
  std::atomic<bool> stop{false};
  std::vector<std::thread> spinners;
  for (int i = 0; i < load; ++i) {
    spinners.emplace_back([&stop] {
      volatile unsigned long n = 0;
      while (!stop.load(std::memory_order_relaxed)) n = n + 1;
    });
  }
  const std::string rt =
      "--rt-priority " + std::to_string(priority) + " --cpu " + std::to_string(cpu) + " --lock-memory";
  struct Case {
    std::string name;
    std::vector<std::string> options;
  };
  const std::vector<Case> cases = {
      {"SCHED_OTHER, no options", {}},
      {rt, {"--rt-priority", std::to_string(priority), "--cpu", std::to_string(cpu), "--lock-memory"}}};
  std::printf("real time, %.0f s per run, %d busy threads\n\n", seconds, load);
  std::printf(
      "| backend | controller options | load avg | ticks | period med [us] | period p99 | period max | "
      "latency med [us] | latency p99 | latency max | read med [us] | read p99 | pacing overruns | exit |\n");
  std::printf("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n");
  for (const std::string b : {"sim", "ethercat"}) {
    if (backend != "both" && backend != b) continue;
    for (std::size_t i = 0; i < cases.size(); ++i) {
      const double load_average = LoadAverage();
      const std::string dir = "/tmp/bench_realtime/" + b + std::to_string(i);
      const nlohmann::json s =
          b == "sim" ? RunStand(dir, seconds, cases[i].options) : RunEthercat(dir, seconds, cases[i].options);
      if (s.is_null()) continue;
      const auto& p = s["tick_period_us"];
      const auto& l = s["tick_latency_us"];
      const auto& r = s["tick_read_us"];
      std::printf("| %s | %s | %.1f | %llu | %.0f | %.0f | %.0f | %.1f | %.1f | %.0f | %.1f | %.0f | %llu | %s |\n",
                  b.c_str(), cases[i].name.c_str(), load_average, s["ticks"].get<unsigned long long>(),
                  p["median"].get<double>(), p["p99"].get<double>(), p["max"].get<double>(), l["median"].get<double>(),
                  l["p99"].get<double>(), l["max"].get<double>(), r["median"].get<double>(), r["p99"].get<double>(),
                  s["pacing_overruns"].get<unsigned long long>(), s["exit_reason"].get<std::string>().c_str());
      std::fflush(stdout);
    }
  }
  stop = true;
  for (auto& t : spinners) t.join();
  return 0;
}
