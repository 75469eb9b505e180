// The sensor suite: latency in whole physics steps with matching stamps, ideal sensors
// bit-identical, seeded determinism, no allocation in Record / Apply.
#include "sim/sensors/sensor_suite.h"

#include <gtest/gtest.h>

#include "hal/state_bits.h"
#include "test_support/malloc_counter.h"

namespace stride::sim::sensors {
namespace {

constexpr double kH = 0.000625;     // s, physics step
constexpr double kPeriod = 0.0025;  // s, control period (4 steps)

scenario::SensorOptions NoiselessRealistic() {
  scenario::SensorOptions o;
  o.model = scenario::SensorModel::kRealistic;
  auto& i = o.imu;
  i.gyro_noise_density = i.accel_noise_density = i.gyro_bias_random_walk = i.accel_bias_random_walk = 0;
  i.gyro_bias_init_std = i.accel_bias_init_std = i.roll_pitch_error_std_rad = 0;
  o.encoders.bits = 52;  // steps of 1.4e-15 rad
  o.encoders.position_noise_rad = o.encoders.velocity_noise_radps = 0;
  o.torque.noise_nm = 0;
  o.torque.bandwidth_hz = 1e5;  // passes the torque within 2e-11 per step
  return o;
}

SensorTruth Ramp(int k) {
  SensorTruth t;
  t.stamp_ns = std::llround(k * kH * 1e9);
  for (int j = 0; j < hal::kNumJoints; ++j) {
    t.q[j] = 0.001 * k + j;
    t.qd[j] = 0.01 * k - j;
    t.tau[j] = 0.1 * k;
  }
  t.imu.accel_imu = {0.5 * k, 0, 9.81};
  t.imu.gyro_imu = {0, 0.02 * k, 0};
  return t;
}

TEST(SensorSuite, JointsAndImuArriveWithTheirLatencyAndTheJointsStamp) {
  scenario::SensorOptions o = NoiselessRealistic();
  o.joint_latency_s = 0.00125;  // 2 steps
  o.imu.latency_s = 0.0025;     // 4 steps, of which MuJoCo's sensordata already lags 1
  SensorSuite s;
  s.Configure(o, 1, kH, kPeriod, 1);
  EXPECT_EQ(s.joint_delay_steps(), 2);
  EXPECT_EQ(s.imu_delay_steps(), 3);
  EXPECT_EQ(s.imu_window_steps(), 4);
  s.Reset(Ramp(0));
  hal::RobotState state;
  for (int k = 1; k <= 40; ++k) {
    s.Record(Ramp(k));
    if (k % 4 != 0) continue;
    s.Apply(state);
    const int kj = std::max(0, k - 2), ki = k - 3;
    EXPECT_EQ(state.stamp_ns, Ramp(kj).stamp_ns);
    EXPECT_NEAR(state.q[3], Ramp(kj).q[3], 1e-12);
    EXPECT_NEAR(state.qd[5], Ramp(kj).qd[5], 1e-12);
    EXPECT_NEAR(state.tau[0], Ramp(kj).tau[0], 1e-9);
    // the IMU: the mean over the period's four records ending at the late one (records
    // before the first are the Reset state, Ramp(0))
    double accel = 0.0, gyro = 0.0;
    for (int m = 0; m < 4; ++m) {
      accel += Ramp(std::max(0, ki - m)).imu.accel_imu[0] / 4;
      gyro += Ramp(std::max(0, ki - m)).imu.gyro_imu[1] / 4;
    }
    EXPECT_NEAR(state.imu.accel_imu[0], accel, 1e-12);
    EXPECT_NEAR(state.imu.gyro_imu[1], gyro, 1e-12);
  }
}

TEST(SensorSuite, LatencyRoundsToWholePhysicsSteps) {
  scenario::SensorOptions o = NoiselessRealistic();
  o.joint_latency_s = 0.001;  // 1.6 steps -> 2
  o.imu.latency_s = 0.0;      // cannot be younger than MuJoCo's own lag
  SensorSuite s;
  s.Configure(o, 1, kH, kPeriod, 1);
  EXPECT_EQ(s.joint_delay_steps(), 2);
  EXPECT_EQ(s.imu_delay_steps(), 0);
}

TEST(SensorSuite, IdealLeavesTheStateBitIdentical) {
  scenario::SensorOptions o;  // ideal
  SensorSuite s;
  s.Configure(o, 1, kH, kPeriod, 1);
  s.Reset(Ramp(0));
  hal::RobotState state;
  state.stamp_ns = 123456789;
  for (int j = 0; j < hal::kNumJoints; ++j) state.q[j] = std::sin(j);
  state.imu.accel_imu = {0.1, 0.2, 9.7};
  state.imu.quat_world_imu = {0.9, 0.1, 0.2, 0.3};
  const hal::RobotState before = state;
  for (int k = 1; k <= 8; ++k) s.Record(Ramp(k));
  s.Apply(state);
  EXPECT_TRUE(hal::SameBits(before, state));
}

TEST(SensorSuite, RealisticIsSeededAndLeavesTheTruthAlone) {
  scenario::SensorOptions o;
  o.model = scenario::SensorModel::kRealistic;  // the shipped realistic defaults
  SensorSuite a, b, c;
  a.Configure(o, 7, kH, kPeriod, 1);
  b.Configure(o, 7, kH, kPeriod, 1);
  c.Configure(o, 8, kH, kPeriod, 1);
  for (SensorSuite* s : {&a, &b, &c}) s->Reset(Ramp(0));
  hal::RobotState sa, sb, sc;
  sa.truth.valid = 1;
  sa.truth.p_world_base = {1, 2, 3};
  sb.truth = sc.truth = sa.truth;
  const hal::GroundTruth truth = sa.truth;
  for (int k = 1; k <= 400; ++k) {
    for (SensorSuite* s : {&a, &b, &c}) s->Record(Ramp(k));
    if (k % 4 != 0) continue;
    a.Apply(sa);
    b.Apply(sb);
    c.Apply(sc);
    ASSERT_TRUE(hal::SameBits(sa, sb)) << k;
    EXPECT_NE(sa.imu.gyro_imu[0], sc.imu.gyro_imu[0]);
    EXPECT_NE(sa.q[0], Ramp(k - 2).q[0]);  // noise and quantisation reached the joints
    ASSERT_TRUE(hal::SameBits(sa.truth, truth));
  }
}

TEST(SensorSuite, RecordAndApplyDoNotAllocate) {
  if (!testing::kMallocCounterAvailable) GTEST_SKIP() << "malloc counter unavailable under ASan";
  scenario::SensorOptions o;
  o.model = scenario::SensorModel::kRealistic;
  SensorSuite s;
  s.Configure(o, 7, kH, kPeriod, 1);
  s.Reset(Ramp(0));
  hal::RobotState state;
  testing::MallocCounter counter;
  for (int k = 1; k <= 400; ++k) {
    s.Record(Ramp(k));
    if (k % 4 == 0) s.Apply(state);
  }
  EXPECT_EQ(counter.count(), 0u);
}

}  // namespace
}  // namespace stride::sim::sensors
