// Whole-body controller solve time per control tick (issue 4 goal: median < 0.2 ms,
// max < 1 ms). Each benchmark iteration is one WholeBodyController::Solve on the next
// state of a seeded 400-state sequence (perturbed standing poses with velocities,
// tracking references and swing-foot accelerations, default config/wbc/wbc.yaml):
//   trot:  two diagonal stance legs, the pair switching every 100 ticks (0.25 s)
//   stand: four stance legs
//   dynamics_only: the rigid-body part alone (M, h, Jacobians, Jdot u)
// Every tick is timed individually, by wall clock (median_us, p99_us, max_us) and by
// the thread's CPU clock (cpu_median_us, cpu_max_us: excludes time the thread was
// preempted, which dominates the wall-clock max on a loaded 2-core machine).
// Is the worst tick algorithmic or noise? Per tick the active-set iterations summed over
// the levels are recorded (iters_median, iters_max, iters_at_cpu_max); afterwards the
// inputs of the slowest CPU tick and of the most-iterations tick are solved again
// 200 times each (worst_cpu_input_cpu_median_us, most_iters_input_cpu_median_us): a
// worst case that is the solver's shows up again there, a preemption does not.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <ctime>
#include <random>
#include <vector>

#include "support/tick_timing.h"
#include "wbc/whole_body_controller.h"

namespace stride::wbc {
namespace {

using bench::ReportTickTimes;
using bench::ThreadCpuMicros;

const std::string kRobot = std::string(STRIDE_SOURCE_DIR) + "/models/anymal/anymal.xml";
const std::string kConfig = std::string(STRIDE_SOURCE_DIR) + "/config/wbc/wbc.yaml";

std::vector<WbcInput> MakeInputs(const model::RobotModel& model, bool trot) {
  std::mt19937 rng(42);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<WbcInput> inputs;
  model::RobotData data(model);
  for (int k = 0; k < 400; ++k) {
    WbcInput in;
    in.base.p_world_base = {0.01 * u(rng), 0.01 * u(rng), model.KeyframeBaseHeight("stand") + 0.01 * u(rng)};
    in.base.quat_world_base = Eigen::Vector4d(1.0, 0.03 * u(rng), 0.03 * u(rng), 0.05 * u(rng)).normalized();
    in.base.v_world_base = {0.4 + 0.1 * u(rng), 0.1 * u(rng), 0.05 * u(rng)};
    in.base.omega_base = 0.3 * Eigen::Vector3d(u(rng), u(rng), u(rng));
    in.q = model.KeyframeJoints("stand");
    for (int j = 0; j < 12; ++j) {
      in.q[j] += 0.08 * u(rng);
      in.qd[j] = 2.0 * u(rng);
    }
    const bool pair = (k / 100) % 2 == 0;
    for (int leg = 0; leg < 4; ++leg) {
      const bool diagonal_a = leg == 0 || leg == 3;
      in.stance[leg] = !trot || (diagonal_a == pair);
    }
    model::SetState(model, data, in.base, in.q, in.qd);
    in.p_world_com_ref = Eigen::Map<const Eigen::Vector3d>(data.mj()->subtree_com + 3 * model.base_body()) +
                         0.01 * Eigen::Vector3d(u(rng), u(rng), u(rng));
    in.v_world_com_ref = {0.4, 0.0, 0.0};
    in.a_world_com_ref = 0.5 * Eigen::Vector3d(u(rng), u(rng), u(rng));
    in.quat_world_base_ref = Eigen::Vector4d(1, 0, 0, 0);
    for (int leg = 0; leg < 4; ++leg) {
      in.p_world_foot_ref[leg] = model::FootPosition(model, data, leg) + Eigen::Vector3d(0.01, 0.0, 0.02);
      in.v_world_foot_ref[leg] = {0.8, 0.0, 0.3 * u(rng)};
      in.a_world_foot_ref[leg] = 2.0 * Eigen::Vector3d(u(rng), u(rng), u(rng));
    }
    inputs.push_back(in);
  }
  return inputs;
}

int TotalIterations(const WbcOutput& out) {
  int n = 0;
  for (const auto& level : out.levels) n += level.qp_iterations;
  return n;
}

// Median thread-CPU time of `repeats` solves of one input.
double RepeatedCpuMedian(WholeBodyController& wbc, const WbcInput& input, int repeats) {
  WbcOutput out;
  std::vector<double> cpu_us;
  cpu_us.reserve(repeats);
  for (int i = 0; i < repeats; ++i) {
    const double start = ThreadCpuMicros();
    wbc.Solve(input, out);
    cpu_us.push_back(ThreadCpuMicros() - start);
    benchmark::DoNotOptimize(out.tau.data());
  }
  std::sort(cpu_us.begin(), cpu_us.end());
  return cpu_us[cpu_us.size() / 2];
}

void BM_WbcSolve(benchmark::State& state, bool trot) {
  const model::RobotModel model(kRobot);
  WholeBodyController wbc(model, LoadWbcConfig(kConfig));
  const std::vector<WbcInput> inputs = MakeInputs(model, trot);
  WbcOutput out;
  std::vector<double> us, cpu_us;
  std::vector<int> iterations, input_index;
  us.reserve(1 << 20);
  cpu_us.reserve(1 << 20);
  iterations.reserve(1 << 20);
  input_index.reserve(1 << 20);
  size_t k = 0;
  int relaxed = 0, failed = 0;
  for (auto _ : state) {
    const double cpu_start = ThreadCpuMicros();
    const auto start = std::chrono::steady_clock::now();
    const size_t index = k++ % inputs.size();
    const WbcStatus status = wbc.Solve(inputs[index], out);
    const auto stop = std::chrono::steady_clock::now();
    const double cpu_stop = ThreadCpuMicros();
    benchmark::DoNotOptimize(out.tau.data());
    relaxed += status == WbcStatus::kRelaxed;
    failed += status == WbcStatus::kLevelFailed || status == WbcStatus::kInvalidInput;
    if (us.size() < us.capacity()) {
      us.push_back(std::chrono::duration<double, std::micro>(stop - start).count());
      cpu_us.push_back(cpu_stop - cpu_start);
      iterations.push_back(TotalIterations(out));
      input_index.push_back(static_cast<int>(index));
    }
  }
  const size_t slowest = std::max_element(cpu_us.begin(), cpu_us.end()) - cpu_us.begin();
  const size_t most = std::max_element(iterations.begin(), iterations.end()) - iterations.begin();
  state.counters["iters_at_cpu_max"] = iterations[slowest];
  state.counters["worst_cpu_input_cpu_median_us"] = RepeatedCpuMedian(wbc, inputs[input_index[slowest]], 200);
  state.counters["most_iters_input_cpu_median_us"] = RepeatedCpuMedian(wbc, inputs[input_index[most]], 200);
  std::vector<int> sorted_iterations = iterations;
  std::sort(sorted_iterations.begin(), sorted_iterations.end());
  state.counters["iters_median"] = sorted_iterations[sorted_iterations.size() / 2];
  state.counters["iters_max"] = sorted_iterations.back();
  ReportTickTimes(state, us, cpu_us);
  state.counters["failed"] = failed;
  state.counters["relaxed"] = relaxed;
}

void BM_DynamicsOnly(benchmark::State& state) {
  const model::RobotModel model(kRobot);
  model::RobotData data(model);
  const std::vector<WbcInput> inputs = MakeInputs(model, true);
  WbcDynamics dyn;
  std::vector<double> us, cpu_us;
  us.reserve(1 << 20);
  cpu_us.reserve(1 << 20);
  size_t k = 0;
  for (auto _ : state) {
    const WbcInput& in = inputs[k++ % inputs.size()];
    const double cpu_start = ThreadCpuMicros();
    const auto start = std::chrono::steady_clock::now();
    ComputeWbcDynamics(model, data, in.base, in.q, in.qd, {}, dyn);
    const auto stop = std::chrono::steady_clock::now();
    const double cpu_stop = ThreadCpuMicros();
    benchmark::DoNotOptimize(dyn.h.data());
    if (us.size() < us.capacity()) {
      us.push_back(std::chrono::duration<double, std::micro>(stop - start).count());
      cpu_us.push_back(cpu_stop - cpu_start);
    }
  }
  ReportTickTimes(state, us, cpu_us);
}

BENCHMARK_CAPTURE(BM_WbcSolve, trot, true)->Unit(benchmark::kMicrosecond)->MinTime(2.0);
BENCHMARK_CAPTURE(BM_WbcSolve, stand, false)->Unit(benchmark::kMicrosecond)->MinTime(2.0);
BENCHMARK(BM_DynamicsOnly)->Unit(benchmark::kMicrosecond)->MinTime(1.0);

}  // namespace
}  // namespace stride::wbc

BENCHMARK_MAIN();
