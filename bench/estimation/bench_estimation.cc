// ContactEstimator::Update per control tick. Each iteration is one Update on the next
// state of a seeded 400-state sequence (perturbed standing poses with base and joint
// velocities and torques, stamps 2.5 ms apart), default config/estimation/contact.yaml:
//   update:              Update alone (model::SetState done outside the timing, as the
//                        400 Hz loop does it once for every user of the model)
//   set_state_and_update model::SetState + Update (the cost if the estimator had its
//                        own RobotData)
// Every tick is timed by wall clock (median_us, p99_us, max_us) and by the thread's CPU
// clock (cpu_*: excludes preemption, which dominates the wall-clock max on a loaded
// 2-core machine).
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <ctime>
#include <random>
#include <vector>

#include "estimation/contact_config.h"
#include "estimation/contact_estimator.h"
#include "support/tick_timing.h"

namespace stride::estimation {
namespace {

using bench::ReportTickTimes;
using bench::ThreadCpuMicros;

const std::string kRobot = std::string(STRIDE_SOURCE_DIR) + "/models/anymal/anymal.xml";
const std::string kConfig = std::string(STRIDE_SOURCE_DIR) + "/config/estimation/contact.yaml";

struct Input {
  model::BaseState base;
  hal::RobotState state;
  model::Vector12 q, qd;
};

std::vector<Input> MakeInputs(const model::RobotModel& model) {
  std::mt19937 rng(42);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<Input> inputs(400);
  for (size_t k = 0; k < inputs.size(); ++k) {
    Input& in = inputs[k];
    in.base.p_world_base = {0.01 * u(rng), 0.01 * u(rng), model.KeyframeBaseHeight("stand")};
    in.base.quat_world_base = Eigen::Vector4d(1.0, 0.03 * u(rng), 0.03 * u(rng), 0.05 * u(rng)).normalized();
    in.base.v_world_base = {0.4 + 0.1 * u(rng), 0.1 * u(rng), 0.05 * u(rng)};
    in.base.omega_base = 0.3 * Eigen::Vector3d(u(rng), u(rng), u(rng));
    in.q = model.KeyframeJoints("stand");
    for (int j = 0; j < 12; ++j) {
      in.q[j] += 0.08 * u(rng);
      in.qd[j] = 2.0 * u(rng);
      in.state.q[j] = in.q[j];
      in.state.qd[j] = in.qd[j];
      in.state.tau[j] = 20.0 * u(rng);
    }
    in.state.stamp_ns = 2500000 * static_cast<std::int64_t>(k + 1);
  }
  return inputs;
}

void BM_ContactEstimatorUpdate(benchmark::State& state, bool with_set_state) {
  const model::RobotModel model(kRobot);
  model::RobotData data(model);
  ContactEstimator estimator;
  estimator.Configure(model, LoadContactConfigFile(kConfig).estimator);
  std::vector<Input> inputs = MakeInputs(model);
  std::vector<double> us, cpu_us;
  us.reserve(1 << 20);
  cpu_us.reserve(1 << 20);
  size_t k = 0;
  for (auto _ : state) {
    Input& in = inputs[k % inputs.size()];
    in.state.stamp_ns = 2500000 * static_cast<std::int64_t>(++k);  // every tick an observer step
    if (!with_set_state) model::SetState(model, data, in.base, in.q, in.qd);
    const double cpu_start = ThreadCpuMicros();
    const auto start = std::chrono::steady_clock::now();
    if (with_set_state) model::SetState(model, data, in.base, in.q, in.qd);
    const ContactEstimateStatus status = estimator.Update(model, data, in.state);
    const auto stop = std::chrono::steady_clock::now();
    const double cpu_stop = ThreadCpuMicros();
    benchmark::DoNotOptimize(status);
    benchmark::DoNotOptimize(estimator.estimate().normal_force.data());
    if (us.size() < us.capacity()) {
      us.push_back(std::chrono::duration<double, std::micro>(stop - start).count());
      cpu_us.push_back(cpu_stop - cpu_start);
    }
  }
  ReportTickTimes(state, us, cpu_us);
  state.counters["initializations"] = static_cast<double>(estimator.counters().initializations);
}

BENCHMARK_CAPTURE(BM_ContactEstimatorUpdate, update, false)->Unit(benchmark::kMicrosecond)->MinTime(1.0);
BENCHMARK_CAPTURE(BM_ContactEstimatorUpdate, set_state_and_update, true)->Unit(benchmark::kMicrosecond)->MinTime(1.0);

}  // namespace
}  // namespace stride::estimation

BENCHMARK_MAIN();
