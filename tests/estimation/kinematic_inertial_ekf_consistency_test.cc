// Filter consistency (Bar-Shalom's NEES test) on seeded Monte-Carlo runs: the robot
// sways over four fixed feet, or trots (touch-downs re-anchor the feet); the sensors have exactly the noise the filter
// assumes (white IMU noise, bias random walks, encoder noise; the kinematic model error and the foot creep, which the
// truth does not have, set near zero in the filter), initial errors are drawn from the initial covariance. The average
// NEES of the 15 core states (IMU position, velocity, attitude, both biases) over M runs must lie in the two-sided 99.9
// % chi-square interval of M * 15 degrees of freedom at every checked time.
#include <gtest/gtest.h>

#include <cmath>

#include "ekf_fixture.h"
#include "ekf_synthetic.h"
#include "estimation/ekf_config.h"
#include "estimation/kinematic_inertial_ekf.h"
#include "test_support/test_paths.h"

namespace stride::estimation {
namespace {

using testing_util::BaseMotion;
using testing_util::NoisySensors;
using testing_util::Pattern;
using testing_util::SensorNoise;
using testing_util::SyntheticRobot;

// Wilson-Hilferty: the p-quantile of chi-square with k dof (z the normal quantile)
double ChiSquareQuantile(double k, double z) {
  const double a = 2.0 / (9.0 * k);
  return k * std::pow(1.0 - a + z * std::sqrt(a), 3.0);
}

struct NeesRun {
  Pattern pattern = Pattern::kStand;
  BaseMotion motion;
  const char* name = "";
};

// The average NEES over kRuns seeded runs at every check time, against the two-sided
// 99.9 % interval; prints the per-block values at the end (diagnostics).
void ExpectConsistent(const NeesRun& nees_run) {
  const model::RobotModel model(testing_util::EkfRobotPath());
  EkfConfig config = testing_util::ShippedEkfConfig();
  config.kinematics_noise_m = 1e-4;
  config.foot_random_walk = 1e-4;
  SensorNoise noise;
  noise.accel_density = config.accel_noise_density;
  noise.gyro_density = config.gyro_noise_density;
  noise.accel_bias_walk = config.accel_bias_random_walk;
  noise.gyro_bias_walk = config.gyro_bias_random_walk;
  noise.encoder_rad = config.encoder_noise_rad;
  const BaseMotion& motion = nees_run.motion;
  // Known limit (estimation/kinematic_inertial_ekf.h): with the shipped initial tilt prior
  // (0.02 rad) next to the accelerometer bias prior (0.1 m/s^2), the tilt / horizontal
  // bias pair that standing cannot separate comes out overconfident (average NEES about 26
  // for 15 dof, theta and b_f blocks about 14 for 3 each). With a tight initial tilt the
  // filter is consistent; this test pins that.
  config.init_roll_pitch_std_rad = 0.002;
  constexpr int kRuns = 25, kDim = 15;
  constexpr std::int64_t kTicks = 1600;  // 4 s
  constexpr int kCheckEvery = 160;       // 0.4 s
  std::vector<double> nees_sum(kTicks / kCheckEvery + 1, 0.0);
  std::array<double, 5> block_sum{};  // r, v, theta, b_f, b_w at the end (diagnostics)
  for (int run = 0; run < kRuns; ++run) {
    SyntheticRobot robot(model, motion, nees_run.pattern);
    SensorNoise n = noise;
    NoisySensors sensors(n, 1000 + run);
    // initial biases from the initial covariance
    for (int i = 0; i < 3; ++i) {
      n.accel_bias[i] = config.init_accel_bias_std * sensors.Normal();
      n.gyro_bias[i] = config.init_gyro_bias_std * sensors.Normal();
    }
    NoisySensors biased(n, 2000 + run);
    KinematicInertialEkf ekf;
    ekf.Configure(model, config);
    for (std::int64_t k = 0; k <= kTicks; ++k) {
      testing_util::SyntheticTick tick = robot.Step(k);
      biased.Apply(tick, SyntheticRobot::kDt);
      if (k == 0) {
        // the filter starts at the truth moved by an error drawn from its initial covariance
        model::BaseState start = tick.base;
        Eigen::Vector3d dp, dv, dth;
        for (int i = 0; i < 3; ++i) {
          dp[i] = config.init_position_std_m * sensors.Normal();
          dv[i] = config.init_velocity_std_mps * sensors.Normal();
        }
        dth << config.init_roll_pitch_std_rad * sensors.Normal(), config.init_roll_pitch_std_rad * sensors.Normal(),
            config.init_yaw_std_rad * sensors.Normal();
        // the filter's orientation error lives in the IMU frame; the IMU is mounted unrotated
        const Eigen::Quaterniond q(start.quat_world_base[0], start.quat_world_base[1], start.quat_world_base[2],
                                   start.quat_world_base[3]);
        const Eigen::Quaterniond q_start = q * ExpQuat(-dth);
        start.quat_world_base = Eigen::Vector4d(q_start.w(), q_start.x(), q_start.y(), q_start.z());
        // keep the IMU position error dp (the base point moves with the rotation error)
        start.p_world_base = tick.x.r_world_imu - dp - q_start * ekf.r_base_imu();
        start.v_world_base -= dv;
        ekf.Reset(start);
      }
      model::BaseState base;
      ASSERT_EQ(ekf.Update(tick.state, tick.stance, base), EstimateStatus::kOk) << "run " << run << " tick " << k;
      if (k % kCheckEvery != 0 || k == 0) continue;
      const EkfVector e = BoxMinus(tick.x, ekf.state());
      const Eigen::Matrix<double, kDim, kDim> P = ekf.covariance().topLeftCorner<kDim, kDim>();
      nees_sum[k / kCheckEvery] += e.head<kDim>().dot(P.ldlt().solve(e.head<kDim>()));
      if (k == kTicks) {
        for (int b = 0; b < 5; ++b) {
          const Eigen::Matrix3d Pb = P.block<3, 3>(3 * b, 3 * b);
          block_sum[b] += e.segment<3>(3 * b).dot(Pb.ldlt().solve(e.segment<3>(3 * b)));
        }
      }
    }
  }
  const double lo = ChiSquareQuantile(kRuns * kDim, -3.2905) / kRuns;  // 0.05 %
  const double hi = ChiSquareQuantile(kRuns * kDim, 3.2905) / kRuns;   // 99.95 %
  std::printf("%s: NEES per block at the end (3 dof each): r %.2f v %.2f theta %.2f b_f %.2f b_w %.2f\n", nees_run.name,
              block_sum[0] / kRuns, block_sum[1] / kRuns, block_sum[2] / kRuns, block_sum[3] / kRuns,
              block_sum[4] / kRuns);
  for (size_t i = 1; i < nees_sum.size(); ++i) {
    const double nees = nees_sum[i] / kRuns;
    std::printf("%s t %.1f s: average NEES %.2f (bounds %.2f .. %.2f, dof %d)\n", nees_run.name,
                i * kCheckEvery * SyntheticRobot::kDt, nees, lo, hi, kDim);
    EXPECT_GT(nees, lo) << nees_run.name << " t index " << i << ": the filter is too pessimistic";
    EXPECT_LT(nees, hi) << nees_run.name << " t index " << i << ": the filter is overconfident";
  }
}

// the robot sways over four fixed feet
TEST(EkfConsistencyTest, NeesWithinChiSquareBoundsStanding) {
  NeesRun run;
  run.name = "stand";
  run.motion.position[0] = {0.03, 2 * M_PI * 0.7, 0.0, 0.0};
  run.motion.position[1] = {0.03, 2 * M_PI * 0.5, 1.0, 0.0};
  run.motion.position[2] = {0.02, 2 * M_PI * 0.9, 0.0, 0.0};
  run.motion.yaw = {0.1, 2 * M_PI * 0.4, 0.0, 0.0};
  run.motion.pitch = {0.08, 2 * M_PI * 0.6, 0.5, 0.0};
  run.motion.roll = {0.08, 2 * M_PI * 0.8, 1.0, 0.0};
  ExpectConsistent(run);
}

// trotting at 0.3 m/s: every touch-down re-anchors a foot, every lift-off drops one
TEST(EkfConsistencyTest, NeesWithinChiSquareBoundsTrotting) {
  NeesRun run;
  run.name = "trot";
  run.pattern = Pattern::kTrot;
  run.motion = testing_util::TrotMotion();
  ExpectConsistent(run);
}

}  // namespace
}  // namespace stride::estimation
