// KinematicInertialEkf::Update and EkfStateEstimator::Update per control tick, on a seeded
// 1200-tick synthetic trot (tests/estimation/ekf_synthetic.h: analytic base motion,
// inverse kinematics, ideal IMU plus datasheet noise), shipped config/estimation/ekf.yaml:
//   filter:          the EKF alone (kinematics of the four legs, prediction, gate, update)
//   with_contacts:   EkfStateEstimator: model::SetState + the contact estimator + the EKF
//                    (what estimation.estimator: ekf costs the 400 Hz loop)
// Every tick is timed by wall clock (median_us, p99_us, max_us) and by the thread's CPU
// clock (cpu_*). Goal: median under 30 us.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <ctime>
#include <vector>

#include "estimation/contact_config.h"
#include "estimation/ekf_config.h"
#include "estimation/ekf_state_estimator.h"
#include "estimation/ekf_synthetic.h"
#include "estimation/kinematic_inertial_ekf.h"
#include "support/tick_timing.h"

namespace stride::estimation {
namespace {

using bench::ReportTickTimes;
using bench::ThreadCpuMicros;

using testing_util::SyntheticTick;

const std::string kRobot = std::string(STRIDE_SOURCE_DIR) + "/models/anymal/anymal.xml";

std::vector<SyntheticTick> MakeTicks(const model::RobotModel& model) {
  testing_util::BaseMotion m;
  m.position[0] = {0.02, 2 * M_PI, 0.0, 0.3};
  m.position[2] = {0.01, 2 * M_PI * 1.7, 0.0, 0.0};
  m.pitch = {0.05, 2 * M_PI * 0.8, 0.5, 0.0};
  m.roll = {0.05, 2 * M_PI * 1.1, 1.0, 0.0};
  testing_util::SyntheticRobot robot(model, m, testing_util::Pattern::kTrot);
  testing_util::SensorNoise n;
  n.accel_density = 6e-4;
  n.gyro_density = 1.7e-4;
  n.encoder_rad = 2e-4;
  testing_util::NoisySensors sensors(n, 42);
  std::vector<SyntheticTick> ticks;
  model::RobotData data(model);
  for (int k = 0; k < 1200; ++k) {
    SyntheticTick t = robot.Step(k);
    sensors.Apply(t, testing_util::SyntheticRobot::kDt);
    model::Vector12 q;
    for (int j = 0; j < 12; ++j) q[j] = t.state.q[j];
    model::SetState(model, data, t.base, q, model::Vector12::Zero());
    const model::Vector12 tau = model::GravityCompensationTorques(model, data, t.stance);
    for (int j = 0; j < 12; ++j) t.state.tau[j] = tau[j];
    ticks.push_back(t);
  }
  return ticks;
}

void BM_EkfUpdate(benchmark::State& state, bool with_contacts) {
  const model::RobotModel model(kRobot);
  const EkfConfig config = LoadEkfConfigFile(std::string(STRIDE_SOURCE_DIR) + "/config/estimation/ekf.yaml");
  const ContactEstimatorConfig contact =
      LoadContactConfigFile(std::string(STRIDE_SOURCE_DIR) + "/config/estimation/contact.yaml").estimator;
  std::vector<SyntheticTick> ticks = MakeTicks(model);
  KinematicInertialEkf ekf;
  ekf.Configure(model, config);
  EkfStateEstimator estimator(model, config, contact);
  std::vector<double> us, cpu_us;
  us.reserve(1 << 20);
  cpu_us.reserve(1 << 20);
  model::BaseState base;
  std::int64_t k = 0;
  for (auto _ : state) {
    SyntheticTick& t = ticks[static_cast<size_t>(k) % ticks.size()];
    t.state.stamp_ns = 2500000 * k++;  // the sequence repeats; time goes on
    const double cpu_start = ThreadCpuMicros();
    const auto start = std::chrono::steady_clock::now();
    const EstimateStatus status = with_contacts ? estimator.Update(t.state, base) : ekf.Update(t.state, t.stance, base);
    const auto stop = std::chrono::steady_clock::now();
    const double cpu_stop = ThreadCpuMicros();
    benchmark::DoNotOptimize(status);
    benchmark::DoNotOptimize(base.v_world_base.data());
    if (us.size() < us.capacity()) {
      us.push_back(std::chrono::duration<double, std::micro>(stop - start).count());
      cpu_us.push_back(cpu_stop - cpu_start);
    }
  }
  ReportTickTimes(state, us, cpu_us);
}

BENCHMARK_CAPTURE(BM_EkfUpdate, filter, false)->Unit(benchmark::kMicrosecond)->MinTime(1.0);
BENCHMARK_CAPTURE(BM_EkfUpdate, with_contacts, true)->Unit(benchmark::kMicrosecond)->MinTime(1.0);

}  // namespace
}  // namespace stride::estimation

BENCHMARK_MAIN();
