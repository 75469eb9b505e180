#include "sim/sensors/sensor_suite.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace stride::sim::sensors {

void SensorSuite::Configure(const scenario::SensorOptions& options, std::uint64_t seed, double physics_step_s,
                            double output_period_s, int imu_lag_steps) {
  if (!(physics_step_s > 0.0) || !(output_period_s > 0.0) || imu_lag_steps < 0) {
    throw std::invalid_argument("sensor suite: steps must be > 0, imu_lag_steps >= 0");
  }
  options_ = options;
  output_period_s_ = output_period_s;
  joint_delay_ = static_cast<int>(std::lround(options.joint_latency_s / physics_step_s));
  imu_delay_ = std::max(0, static_cast<int>(std::lround(options.imu.latency_s / physics_step_s)) - imu_lag_steps);
  imu_window_ = std::max(1, static_cast<int>(std::lround(output_period_s / physics_step_s)));
  ring_.assign(static_cast<size_t>(std::max(joint_delay_, imu_delay_ + imu_window_ - 1) + 1), SensorTruth{});
  head_ = 0;
  imu_.Configure(options.imu, seed);
  encoders_.Configure(options.encoders, seed);
  torque_.Configure(options.torque, physics_step_s, seed);
}

void SensorSuite::Reset(const SensorTruth& now) {
  std::fill(ring_.begin(), ring_.end(), now);
  head_ = 0;
  imu_.Reset();
  encoders_.Reset();
  torque_.Reset(now.tau);
}

void SensorSuite::Record(const SensorTruth& sample) {
  if (!realistic()) return;
  head_ = (head_ + 1) % static_cast<int>(ring_.size());
  SensorTruth& slot = ring_[head_];
  slot = sample;
  torque_.Filter(sample.tau);
  slot.tau = torque_.filtered();
}

const SensorTruth& SensorSuite::Back(int steps) const {
  const int n = static_cast<int>(ring_.size());
  return ring_[((head_ - steps) % n + n) % n];
}

void SensorSuite::Apply(hal::RobotState& state) {
  if (!realistic()) return;
  const SensorTruth& joints = Back(joint_delay_);
  state.stamp_ns = joints.stamp_ns;
  encoders_.Measure(joints.q, joints.qd, state.q, state.qd);
  torque_.Measure(joints.tau, state.tau);
  // the IMU integrates over its output period: the rate and specific force of the window's
  // physics steps averaged (its delta-angle and delta-velocity over the period), the
  // attitude of the window's newest step
  ImuTruth window = Back(imu_delay_).imu;
  for (int k = 1; k < imu_window_; ++k) {
    const ImuTruth& older = Back(imu_delay_ + k).imu;
    for (int i = 0; i < 3; ++i) {
      window.gyro_imu[i] += older.gyro_imu[i];
      window.accel_imu[i] += older.accel_imu[i];
    }
  }
  for (int i = 0; i < 3; ++i) {
    window.gyro_imu[i] /= imu_window_;
    window.accel_imu[i] /= imu_window_;
  }
  imu_.Sample(window, output_period_s_, state.imu);
}

}  // namespace stride::sim::sensors
