// Encoder quantisation and noise, the torque sensing's low-pass and noise.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "sim/sensors/encoder_model.h"
#include "sim/sensors/torque_sensor_model.h"

namespace stride::sim::sensors {
namespace {

// A calibration error per joint kind moves every leg's reading of that kind by it
// (within the quantisation), so the leg kinematics are off as on a miscalibrated robot.
TEST(EncoderModel, CalibrationOffsetShiftsEachJointKind) {
  scenario::EncoderOptions o;
  o.bits = 24;
  o.position_noise_rad = 0.0;
  o.velocity_noise_radps = 0.0;
  o.calibration_offset_rad = {0.001, 0.0175, -0.003};
  EncoderModel enc;
  enc.Configure(o, 1);
  hal::JointVector q{}, qd{}, qm{}, qdm{};
  for (int j = 0; j < hal::kNumJoints; ++j) q[j] = 0.1 * j - 0.5;
  enc.Measure(q, qd, qm, qdm);
  for (int j = 0; j < hal::kNumJoints; ++j) {
    EXPECT_NEAR(qm[j] - q[j], o.calibration_offset_rad[j % 3], 0.5 * enc.step_rad() + 1e-15) << j;
  }
  o.calibration_offset_rad[1] = NAN;
  EXPECT_THROW(enc.Configure(o, 1), std::invalid_argument);
}

TEST(EncoderModel, NoiselessReadingsAreWholeStepsWithinHalfAStepUniformError) {
  scenario::EncoderOptions o;
  o.bits = 12;  // 1.53e-3 rad: coarse enough to see
  o.position_noise_rad = 0.0;
  o.velocity_noise_radps = 0.0;
  EncoderModel enc;
  enc.Configure(o, 1);
  const double step = 2.0 * M_PI / 4096.0;
  EXPECT_DOUBLE_EQ(enc.step_rad(), step);
  hal::JointVector q{}, qd{}, qm{}, qdm{};
  double s2 = 0;
  const int n = 20000;
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < hal::kNumJoints; ++j) q[j] = -1.0 + 2.0 * (i * hal::kNumJoints + j) / (n * 12.0) + 1e-7 * j;
    qd.fill(0.3 * i);
    enc.Measure(q, qd, qm, qdm);
    for (int j = 0; j < hal::kNumJoints; ++j) {
      const double k = qm[j] / step;
      ASSERT_NEAR(k, std::round(k), 1e-9);
      ASSERT_LE(std::abs(qm[j] - q[j]), 0.5 * step + 1e-15);
      s2 += (qm[j] - q[j]) * (qm[j] - q[j]);
      ASSERT_EQ(qdm[j], qd[j]);
    }
  }
  // a fine sweep through the steps: the error is uniform on [-step/2, step/2]
  EXPECT_NEAR(std::sqrt(s2 / (n * 12.0)), step / std::sqrt(12.0), 0.01 * step / std::sqrt(12.0));
}

TEST(EncoderModel, NoiseAddsToTheQuantisationError) {
  scenario::EncoderOptions o;  // 18 bits, 2.4e-5 rad, 0.01 rad/s
  EncoderModel enc;
  enc.Configure(o, 5);
  hal::JointVector q{}, qd{}, qm{}, qdm{};
  q.fill(0.123456789);
  const int n = 20000;
  double sq = 0, sqd = 0;
  for (int i = 0; i < n; ++i) {
    enc.Measure(q, qd, qm, qdm);
    for (int j = 0; j < hal::kNumJoints; ++j) {
      sq += (qm[j] - q[j]) * (qm[j] - q[j]);
      sqd += qdm[j] * qdm[j];
    }
  }
  const double m = n * 12.0, step = enc.step_rad();
  const double rel = 5.0 / std::sqrt(2.0 * m);
  EXPECT_NEAR(std::sqrt(sqd / m) / o.velocity_noise_radps, 1.0, rel);
  // noise then rounding: variance about sigma^2 + step^2 / 12 (sigma ~ a step: close to it)
  EXPECT_NEAR(std::sqrt(sq / m) / std::sqrt(o.position_noise_rad * o.position_noise_rad + step * step / 12.0), 1.0,
              0.05);
}

TEST(TorqueSensorModel, StepResponseHasTheBandwidthsTimeConstant) {
  scenario::TorqueSensorOptions o;
  o.bandwidth_hz = 70.0;
  o.noise_nm = 0.0;
  const double h = 0.000625;
  TorqueSensorModel t;
  t.Configure(o, h, 1);
  const double tau = 1.0 / (2.0 * M_PI * 70.0);  // 2.27 ms
  EXPECT_DOUBLE_EQ(t.time_constant_s(), tau);
  hal::JointVector in{}, out{};
  in.fill(10.0);
  double crossing = -1.0, prev = 0.0;
  for (int k = 1; k <= 40; ++k) {
    t.Filter(in);
    t.Measure(t.filtered(), out);
    EXPECT_NEAR(out[4], 10.0 * (1.0 - std::exp(-k * h / tau)), 1e-12) << k;
    if (crossing < 0 && out[4] >= 10.0 * (1 - std::exp(-1.0))) {
      // linear interpolation between the samples around 63.2 %
      crossing = (k - 1) * h + h * (10.0 * (1 - std::exp(-1.0)) - prev) / (out[4] - prev);
    }
    prev = out[4];
  }
  EXPECT_NEAR(crossing, tau, 0.05 * tau);
}

TEST(TorqueSensorModel, NoiseHasItsStd) {
  scenario::TorqueSensorOptions o;  // 0.1 N m
  TorqueSensorModel t;
  t.Configure(o, 0.000625, 9);
  hal::JointVector zero{}, out{};
  double s = 0;
  const int n = 20000;
  for (int i = 0; i < n; ++i) {
    t.Measure(zero, out);
    for (double v : out) s += v * v;
  }
  EXPECT_NEAR(std::sqrt(s / (n * 12.0)) / o.noise_nm, 1.0, 5.0 / std::sqrt(2.0 * n * 12.0));
}

}  // namespace
}  // namespace stride::sim::sensors
