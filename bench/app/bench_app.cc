// bench_app: runs locomotion scenarios in lock-step (stride-sim + stride-controller, no
// video) and prints, per scenario, from controller_summary.json and the metrics:
// whole control tick median / max, WBC solve median / max, planner cycle (footholds +
// torso + SQP) median / max, and simulated seconds per wall second of the whole run.
// Usage: bench_app [--hal sim|ethercat] [scenario names...] (default: the flat-ground
// gait scenarios over shared memory). `--hal ethercat` (root) runs them through the
// EtherCAT master and stride-sim's emulated slaves on a veth pair (stride run --hal
// ethercat; the scenarios need an EKF controller config, the default). The
// wall time per control period is the simulator's wall time over its periods (bus or
// shared-memory hand-over, the tick, the planner, the physics).
// Timings are wall clock on whatever machine it runs on (stride-sim shares the cores).
#include <yaml-cpp/yaml.h>

#include <cstdio>
#include <string>
#include <vector>

#include "tools/runner/metrics.h"
#include "tools/runner/scenario_runner.h"

int main(int argc, char** argv) {
  std::vector<std::string> names;
  std::string hal = "sim";
  for (int i = 1; i < argc; ++i) {
    if (std::string(argv[i]) == "--hal" && i + 1 < argc) {
      hal = argv[++i];
    } else {
      names.push_back(argv[i]);
    }
  }
  if (names.empty()) {
    names = {"trot_forward", "static_walk", "flying_trot", "pace", "flying_pace", "dynamic_lateral_walk"};
  }
  stride::runner::RunOptions o;
  o.results_dir = "/tmp/bench_app_results";
  o.run_name = "bench";
  o.bin_dir = std::string(STRIDE_BINARY_DIR) + "/bin";
  o.source_dir = STRIDE_SOURCE_DIR;
  o.hal = hal;
  std::printf("hal %s\n", hal.c_str());
  std::printf(
      "| scenario | passed | tick med [us] | tick max [us] | WBC med [us] | WBC max [us] | "
      "planner med [ms] | planner max [ms] | SQP fallbacks / cycles | wall per period [us] | "
      "sim s / wall s |\n");
  std::printf("|---|---|---|---|---|---|---|---|---|---|---|\n");
  for (const auto& name : names) {
    const auto sc = stride::scenario::LoadScenario(o.source_dir + "/scenarios/" + name + ".yaml");
    const auto outcome = stride::runner::RunScenario(sc, o);
    const auto m = stride::runner::ComputeMetrics(sc, outcome);
    const YAML::Node c = YAML::LoadFile(outcome.run_dir + "/controller_summary.json");
    auto get = [&](const char* key) { return c[key] ? c[key].as<double>() : 0.0; };
    const YAML::Node sim = YAML::LoadFile(outcome.run_dir + "/sim_summary.json");
    const double periods = sim["periods"] ? sim["periods"].as<double>() : 0.0;
    const double wall_per_period_us = periods > 0 ? sim["wall_time_s"].as<double>() / periods * 1e6 : 0.0;
    std::printf("| %s | %s | %.0f | %.0f | %.0f | %.0f | %.2f | %.2f | %.0f / %.0f | %.0f | %.2f |\n", name.c_str(),
                m.passed ? "yes" : "no", get("tick_median_us"), get("tick_max_us"), get("wbc_median_us"),
                get("wbc_max_us"), get("planner_cycle_median_ms"), get("planner_cycle_max_ms"),
                get("planner_sqp_failures"), get("planner_cycles"), wall_per_period_us, m.real_time_factor);
    std::fflush(stdout);
  }
  return 0;
}
