// bench_realtime: tick period jitter of stride-controller in real-time mode, with and
// without the real-time options. Runs scenarios/stand.yaml with `sim: {mode: realtime}`
// (stride-sim and stride-controller started directly, no video) once plain and once with
// --rt-priority P --cpu C --lock-memory, and prints from each controller_summary.json the
// tick period and latency (median, p99, max; us, from the controller's fixed histograms:
// within 1.2 % of the exact order statistic) and the pacing overruns, as a markdown table.
//
// Usage: bench_realtime [--seconds S (20)] [--priority P (80)] [--cpu C (the last CPU)]
//                       [--load N (0): N busy threads at nice 0 compete for the CPUs]
// Needs root (or CAP_SYS_NICE / RLIMIT_RTPRIO and CAP_IPC_LOCK / RLIMIT_MEMLOCK) for the
// second run. Wall clock on whatever machine it runs on: the simulator shares the cores.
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

namespace {

namespace fs = std::filesystem;

pid_t Spawn(const std::vector<std::string>& args, const std::string& log) {
  const pid_t pid = fork();
  if (pid == 0) {
    const int fd = open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    dup2(fd, 1);
    dup2(fd, 2);
    std::vector<char*> argv;
    for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    execv(argv[0], argv.data());
    _exit(127);
  }
  return pid;
}

int Wait(pid_t pid) {
  int status = 0;
  waitpid(pid, &status, 0);
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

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

}  // namespace

int main(int argc, char** argv) {
  double seconds = 20.0;
  int priority = 80, load = 0, cpu = -1;
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string key = argv[i];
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
  std::printf("stand in real time, %.0f s per run, %d busy threads\n\n", seconds, load);
  std::printf(
      "| controller options | load avg | ticks | period med [us] | period p99 | period max | "
      "latency med [us] | latency p99 | latency max | pacing overruns |\n");
  std::printf("|---|---|---|---|---|---|---|---|---|---|\n");
  for (std::size_t i = 0; i < cases.size(); ++i) {
    const double load_average = LoadAverage();
    const nlohmann::json s = RunStand("/tmp/bench_realtime/" + std::to_string(i), seconds, cases[i].options);
    if (s.is_null()) continue;
    const auto& p = s["tick_period_us"];
    const auto& l = s["tick_latency_us"];
    std::printf("| %s | %.1f | %llu | %.0f | %.0f | %.0f | %.1f | %.1f | %.0f | %llu |\n", cases[i].name.c_str(),
                load_average, s["ticks"].get<unsigned long long>(), p["median"].get<double>(), p["p99"].get<double>(),
                p["max"].get<double>(), l["median"].get<double>(), l["p99"].get<double>(), l["max"].get<double>(),
                s["pacing_overruns"].get<unsigned long long>());
    std::fflush(stdout);
  }
  stop = true;
  for (auto& t : spinners) t.join();
  return 0;
}
