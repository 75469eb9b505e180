// KinematicInertialEkf against independent truth (tests/estimation/ekf_synthetic.h: an
// analytic base trajectory, feet fixed in stance, joints by inverse kinematics of the
// robot model, ideal IMU readings plus seeded noise and biases).
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <limits>

#include "ekf_fixture.h"
#include "ekf_synthetic.h"
#include "estimation/contact_config.h"
#include "estimation/ekf_config.h"
#include "estimation/ekf_state_estimator.h"
#include "estimation/kinematic_inertial_ekf.h"
#include "test_support/malloc_counter.h"
#include "test_support/test_paths.h"

namespace stride::estimation {
namespace {

using testing_util::BaseMotion;
using testing_util::DatasheetNoise;
using testing_util::NoisySensors;
using testing_util::Pattern;
using testing_util::SensorNoise;
using testing_util::ShippedEkfConfig;
using testing_util::SyntheticRobot;
using testing_util::SyntheticTick;
using testing_util::TrotMotion;

struct Errors {
  double v_rms = 0.0, v_max = 0.0;  // m/s, base velocity
  double roll_pitch_max = 0.0;      // rad, tilt error (gravity direction)
  double yaw_final = 0.0;           // rad
  double p_final = 0.0;             // m, position drift at the end
  double omega_max = 0.0;           // rad/s
  int ticks = 0;
  std::uint64_t not_ok = 0;
};

struct Scenario {
  double duration_s = 10.0;
  double settle_s = 1.0;  // errors counted from here
  Pattern pattern = Pattern::kStand;
  BaseMotion motion;
  SensorNoise noise = DatasheetNoise();
  EkfConfig config = ShippedEkfConfig();
  unsigned seed = 1;
  // per tick, after the truth and noise are made: may alter the input or the robot
  std::function<void(std::int64_t, SyntheticTick&, SyntheticRobot&, KinematicInertialEkf&)> hook;
};

Errors Simulate(const Scenario& run, KinematicInertialEkf& ekf) {
  const model::RobotModel model(testing_util::EkfRobotPath());
  ekf.Configure(model, run.config);
  SyntheticRobot robot(model, run.motion, run.pattern);
  NoisySensors sensors(run.noise, run.seed);
  Errors e;
  double v_sq = 0.0;
  const auto ticks = static_cast<std::int64_t>(run.duration_s / SyntheticRobot::kDt);
  for (std::int64_t k = 0; k <= ticks; ++k) {
    SyntheticTick tick = robot.Step(k);
    sensors.Apply(tick, SyntheticRobot::kDt);
    if (k == 0) ekf.Reset(tick.base);
    if (run.hook) run.hook(k, tick, robot, ekf);
    model::BaseState base;
    const EstimateStatus status = ekf.Update(tick.state, tick.stance, base);
    if (status != EstimateStatus::kOk) {
      ++e.not_ok;
      continue;
    }
    if (k * SyntheticRobot::kDt < run.settle_s) continue;
    const double dv = (base.v_world_base - tick.base.v_world_base).norm();
    v_sq += dv * dv;
    e.v_max = std::max(e.v_max, dv);
    const Eigen::Quaterniond q(base.quat_world_base[0], base.quat_world_base[1], base.quat_world_base[2],
                               base.quat_world_base[3]);
    const Eigen::Quaterniond q_true(tick.base.quat_world_base[0], tick.base.quat_world_base[1],
                                    tick.base.quat_world_base[2], tick.base.quat_world_base[3]);
    // tilt: the angle between the estimated and true gravity directions in the base frame
    const Eigen::Vector3d z_est = q.conjugate() * Eigen::Vector3d::UnitZ();
    const Eigen::Vector3d z_true = q_true.conjugate() * Eigen::Vector3d::UnitZ();
    e.roll_pitch_max = std::max(e.roll_pitch_max, std::acos(std::clamp(z_est.dot(z_true), -1.0, 1.0)));
    const Eigen::Vector3d rot = LogQuat(q_true.conjugate() * q);
    e.yaw_final = std::abs((q_true * rot).z());
    e.p_final = (base.p_world_base - tick.base.p_world_base).norm();
    e.omega_max = std::max(e.omega_max, (base.omega_base - tick.base.omega_base).norm());
    ++e.ticks;
  }
  e.v_rms = std::sqrt(v_sq / std::max(1, e.ticks));
  return e;
}

TEST(KinematicInertialEkfTest, ReadsTheImuSiteAndGravityFromTheModel) {
  const model::RobotModel model(testing_util::EkfRobotPath());
  KinematicInertialEkf ekf;
  ekf.Configure(model, ShippedEkfConfig());
  // models/anymal/anymal.xml: <site name="imu" pos="0.2488 0.00835 0.04628"/> (anymal_facts.md)
  EXPECT_LT((ekf.r_base_imu() - Eigen::Vector3d(0.2488, 0.00835, 0.04628)).norm(), 1e-12);
  EXPECT_TRUE(ekf.q_base_imu().isApprox(Eigen::Quaterniond::Identity()));
}

TEST(KinematicInertialEkfTest, StaticRobotStaysPut) {
  Scenario run;
  run.duration_s = 20.0;
  KinematicInertialEkf ekf;
  const Errors e = Simulate(run, ekf);
  EXPECT_EQ(e.not_ok, 0u);
  EXPECT_LT(e.p_final, 0.005);         // m after 20 s standing
  EXPECT_LT(e.roll_pitch_max, 0.002);  // rad
  EXPECT_LT(e.yaw_final, 0.002);       // rad
  EXPECT_LT(e.v_max, 0.01);            // m/s
  for (int leg = 0; leg < 4; ++leg) EXPECT_EQ(ekf.counters().gate_rejections[leg], 0u) << leg;
  EXPECT_EQ(ekf.counters().divergences, 0u);
}

TEST(KinematicInertialEkfTest, StaticRobotLearnsConstantBiases) {
  // standing still, a constant bias on every axis; the filter starts unbiased. Roll and
  // pitch errors trade against the horizontal accelerometer bias when standing still, but
  // the kinematics fix the attitude (the feet are not coplanar with gravity alone), so
  // the accelerometer's z bias and the whole gyro bias must be learnt.
  Scenario run;
  run.duration_s = 30.0;
  run.noise.accel_bias = Eigen::Vector3d(0.05, -0.08, 0.1);     // m/s^2
  run.noise.gyro_bias = Eigen::Vector3d(0.004, -0.003, 0.002);  // rad/s
  KinematicInertialEkf ekf;
  const Errors e = Simulate(run, ekf);
  EXPECT_EQ(e.not_ok, 0u);
  const EkfState& x = ekf.state();
  EXPECT_NEAR(x.b_accel_imu.z(), 0.1, 0.01);
  EXPECT_LT((x.b_gyro_imu.head<2>() - Eigen::Vector2d(0.004, -0.003)).norm(), 2e-4);
  // yaw rate bias is unobservable without yaw information: only what the kinematics of
  // the base rotating over four fixed feet give (they do: a yaw turns the feet)
  EXPECT_NEAR(x.b_gyro_imu.z(), 0.002, 2e-4);
  EXPECT_LT(e.v_max, 0.02);
  EXPECT_LT(e.p_final, 0.01);
  // the check can fail: without learning, a 0.004 rad/s gyro bias tilts 0.1 rad in 30 s
  EXPECT_LT(e.roll_pitch_max, 0.01);
}

TEST(KinematicInertialEkfTest, TracksASyntheticTrot) {
  Scenario run;
  run.pattern = Pattern::kTrot;
  run.motion = TrotMotion();
  run.duration_s = 12.0;
  KinematicInertialEkf ekf;
  const Errors e = Simulate(run, ekf);
  EXPECT_EQ(e.not_ok, 0u);
  // stated bounds (README of the estimator): velocity RMS 2 cm/s, tilt 0.01 rad,
  // position drift 5 cm over 3.6 m walked (well inside the "few percent" of references.md)
  EXPECT_LT(e.v_rms, 0.02) << "v_max " << e.v_max;
  EXPECT_LT(e.roll_pitch_max, 0.01);
  EXPECT_LT(e.p_final, 0.05);
  EXPECT_LT(e.omega_max, 0.03);  // the gyro's own noise: 3.4e-3 rad/s per sample and axis
  std::uint64_t touchdowns = 0, rejections = 0;
  for (int leg = 0; leg < 4; ++leg) {
    touchdowns += ekf.counters().touchdowns[leg];
    rejections += ekf.counters().gate_rejections[leg];
  }
  EXPECT_GE(touchdowns, 4u * 18u);  // every foot re-initialised at each of its touch-downs
  EXPECT_EQ(rejections, 0u);
  EXPECT_EQ(ekf.counters().divergences, 0u);
  std::printf("trot: v_rms %.4f m/s, v_max %.4f, tilt_max %.5f rad, p_final %.4f m, yaw_final %.5f rad\n", e.v_rms,
              e.v_max, e.roll_pitch_max, e.p_final, e.yaw_final);
}

// Touch-down impacts in a held IMU sample: an IMU that point-samples its accelerometer once
// per 2.5 ms tick (stride-sim did, at one of four physics steps, before its IMU averaged
// over the period) counts a touch-down spike lasting one step four times or not at all. Here every touch-down puts 40
// m/s^2 (lateral and up, IMU frame) into that tick's sample while the true motion has no impact: a 0.1 m/s velocity
// error per touch-down. The velocity noise that grows with the sample's change against its
// neighbours (accel_change_noise_gain) lets the stance feet correct it; without it the
// filter trusts its velocity and explains the feet with yaw and position (lateral_walk_step
// on ideal sensors before the fix: 7 deg and 12 cm within 0.1 s of one touch-down).
TEST(KinematicInertialEkfTest, TouchdownSpikesInTheHeldImuSampleDoNotDragTheEstimate) {
  std::array<bool, 4> stance_before{};
  const auto spike = [&stance_before](std::int64_t k, SyntheticTick& tick, SyntheticRobot&, KinematicInertialEkf&) {
    bool touchdown = false;
    for (int leg = 0; leg < 4; ++leg) touchdown |= k > 0 && tick.stance[leg] && !stance_before[leg];
    stance_before = tick.stance;
    if (touchdown) {
      tick.state.imu.accel_imu[1] += 40.0 / std::sqrt(2.0);
      tick.state.imu.accel_imu[2] += 40.0 / std::sqrt(2.0);
    }
  };
  Scenario run;
  run.pattern = Pattern::kTrot;
  run.motion = TrotMotion();
  run.duration_s = 12.0;
  run.hook = spike;
  KinematicInertialEkf ekf;
  const Errors robust = Simulate(run, ekf);
  EXPECT_EQ(robust.not_ok, 0u);
  // the spike's own tick cannot be helped (0.1 m/s until the feet correct it, a few ticks);
  // the pose stays within the bounds of TracksASyntheticTrot (no spikes) and well below
  EXPECT_LT(robust.v_rms, 0.03) << "v_max " << robust.v_max;
  EXPECT_LT(robust.roll_pitch_max, 0.01);  // rad
  EXPECT_LT(robust.p_final, 0.01);         // m after 3.6 m walked, 40 touch-downs
  EXPECT_LT(robust.yaw_final, 0.005);      // rad
  // the check can fail: the white-noise model alone is dragged by the spikes
  // (measured: 15x the position drift, 10x the yaw, 7x the tilt)
  stance_before = {};
  run.config.accel_change_noise_gain = 0.0;
  KinematicInertialEkf plain;
  const Errors dragged = Simulate(run, plain);
  EXPECT_GT(dragged.p_final, 5 * robust.p_final);
  EXPECT_GT(dragged.yaw_final, 4 * robust.yaw_final);
  EXPECT_GT(dragged.roll_pitch_max, 3 * robust.roll_pitch_max);
  std::printf(
      "touch-down spikes: with the change noise v_rms %.4f p %.4f yaw %.5f tilt %.5f; without v_rms %.4f p "
      "%.4f yaw %.5f tilt %.5f\n",
      robust.v_rms, robust.p_final, robust.yaw_final, robust.roll_pitch_max, dragged.v_rms, dragged.p_final,
      dragged.yaw_final, dragged.roll_pitch_max);
}

TEST(KinematicInertialEkfTest, SlippingFootIsRejectedAndCounted) {
  // standing; from t = 2 s the LF foot skids 10 cm forward at 2 m/s (its flag stays
  // "stance"): the gate rejects it, the other three feet carry the estimate, the foot is
  // re-anchored where it stopped. (A slow creep, below about 0.5 m/s, stays inside the
  // per-tick gate and is partly absorbed by the foot's random walk: see the header.)
  const auto slip = [](std::int64_t k, SyntheticTick&, SyntheticRobot& robot, KinematicInertialEkf&) {
    if (k >= 800 && k < 820) robot.MoveFoot(0, Eigen::Vector3d(0.1 / 20, 0, 0));
  };
  Scenario run;
  run.duration_s = 4.0;
  run.hook = slip;
  KinematicInertialEkf ekf;
  const Errors gated = Simulate(run, ekf);
  EXPECT_GT(ekf.counters().gate_rejections[0], 0u);
  EXPECT_GE(ekf.counters().slip_reanchors[0], 1u);
  for (int leg = 1; leg < 4; ++leg) EXPECT_EQ(ekf.counters().gate_rejections[leg], 0u) << leg;
  EXPECT_EQ(ekf.counters().divergences, 0u);
  EXPECT_LT(gated.v_max, 0.05);
  EXPECT_LT(gated.p_final, 0.01);
  // the check can fail: without the gate the slip drags the base estimate along
  run.config.innovation_gate_chi2 = 1e6;
  KinematicInertialEkf ungated_ekf;
  const Errors ungated = Simulate(run, ungated_ekf);
  EXPECT_GT(ungated.v_max, 2 * gated.v_max);
  EXPECT_GT(ungated.p_final, 2 * gated.p_final);
  std::printf("slip: gated v_max %.4f p %.4f, ungated v_max %.4f p %.4f; rejections %llu, reanchors %llu\n",
              gated.v_max, gated.p_final, ungated.v_max, ungated.p_final,
              static_cast<unsigned long long>(ekf.counters().gate_rejections[0]),
              static_cast<unsigned long long>(ekf.counters().slip_reanchors[0]));
}

TEST(KinematicInertialEkfTest, DivergenceIsDetectedCountedAndRecovered) {
  // at t = 2 s the filter's position jumps 0.3 m (a corrupted state): no foot agrees with
  // the filter any more, every measurement is rejected; after divergence_time_s it is
  // declared diverged once, the feet re-anchored, and the estimate recovers
  std::vector<EstimateStatus> statuses;
  const auto corrupt = [](std::int64_t k, SyntheticTick&, SyntheticRobot&, KinematicInertialEkf& ekf) {
    if (k != 800) return;
    EkfState x = ekf.state();
    x.r_world_imu += Eigen::Vector3d(0.3, 0.0, 0.0);
    ekf.SetState(x);
  };
  Scenario run;
  run.duration_s = 5.0;
  run.settle_s = 4.0;  // errors after the recovery
  run.hook = corrupt;
  KinematicInertialEkf ekf;
  const Errors e = Simulate(run, ekf);
  EXPECT_EQ(ekf.counters().divergences, 1u);
  EXPECT_EQ(e.not_ok, 1u);  // the one kDiverged tick
  EXPECT_LT(e.v_max, 0.02);
  EXPECT_LT(e.roll_pitch_max, 0.005);
  // position is unobservable: the jump stays (the world frame moved), nothing worse
  EXPECT_NEAR(e.p_final, 0.3, 0.01);
}

TEST(KinematicInertialEkfTest, DivergenceNeedsASustainedRejection) {
  // the same corruption undone after 0.1 s (< divergence_time_s): rejected, not diverged
  const auto corrupt = [](std::int64_t k, SyntheticTick&, SyntheticRobot&, KinematicInertialEkf& ekf) {
    if (k != 800 && k != 840) return;
    EkfState x = ekf.state();
    x.r_world_imu += Eigen::Vector3d(k == 800 ? 0.3 : -0.3, 0.0, 0.0);
    ekf.SetState(x);
  };
  Scenario run;
  run.duration_s = 3.0;
  run.hook = corrupt;
  KinematicInertialEkf ekf;
  Simulate(run, ekf);
  EXPECT_EQ(ekf.counters().divergences, 0u);
  EXPECT_GE(ekf.counters().gate_rejections[0], 30u);
}

class EkfInputTest : public ::testing::Test {
 protected:
  EkfInputTest()
      : model_(testing_util::EkfRobotPath()),
        robot_(model_, BaseMotion{}, Pattern::kStand),
        sensors_(DatasheetNoise(), 5) {
    ekf_.Configure(model_, ShippedEkfConfig());
  }
  SyntheticTick Next() {
    SyntheticTick t = robot_.Step(k_++);
    sensors_.Apply(t, SyntheticRobot::kDt);
    return t;
  }
  model::RobotModel model_;
  SyntheticRobot robot_;
  NoisySensors sensors_;
  KinematicInertialEkf ekf_;
  std::int64_t k_ = 0;
};

TEST_F(EkfInputTest, NanImuFailsWithAReasonAndRecovers) {
  model::BaseState base;
  for (int i = 0; i < 100; ++i) {
    SyntheticTick t = Next();
    ASSERT_EQ(ekf_.Update(t.state, t.stance, base), EstimateStatus::kOk);
  }
  const model::BaseState before = base;
  SyntheticTick t = Next();
  t.state.imu.accel_imu[1] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(ekf_.Update(t.state, t.stance, base), EstimateStatus::kImuInvalid);
  EXPECT_STREQ(ToString(EstimateStatus::kImuInvalid), "imu_invalid");
  EXPECT_EQ(base.p_world_base, before.p_world_base);  // untouched
  t = Next();
  t.state.imu.gyro_imu[2] = std::numeric_limits<double>::infinity();
  EXPECT_EQ(ekf_.Update(t.state, t.stance, base), EstimateStatus::kImuInvalid);
  t = Next();
  t.state.imu.quat_world_imu[0] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(ekf_.Update(t.state, t.stance, base), EstimateStatus::kImuInvalid);
  EXPECT_EQ(ekf_.counters().imu_invalid, 3u);
  t = Next();
  EXPECT_EQ(ekf_.Update(t.state, t.stance, base), EstimateStatus::kOk);
  EXPECT_TRUE(base.p_world_base.allFinite());
  EXPECT_TRUE(ekf_.covariance().allFinite());
  t = Next();
  t.state.q[4] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(ekf_.Update(t.state, t.stance, base), EstimateStatus::kInvalidJoints);
}

TEST_F(EkfInputTest, StaleImuFails) {
  model::BaseState base;
  SyntheticTick t = Next();
  ASSERT_EQ(ekf_.Update(t.state, t.stance, base), EstimateStatus::kOk);
  const hal::ImuReading frozen = t.state.imu;
  const int stale_ticks = ekf_.config().imu_stale_ticks;
  int first_stale = -1;
  for (int i = 1; i < 2 * stale_ticks; ++i) {
    t = Next();
    t.state.imu = frozen;  // joints and stamps go on, the IMU repeats itself
    if (ekf_.Update(t.state, t.stance, base) == EstimateStatus::kImuStale && first_stale < 0) first_stale = i;
  }
  EXPECT_EQ(first_stale, stale_ticks - 1);  // the stale_ticks-th identical reading
  EXPECT_GT(ekf_.counters().imu_stale, 0u);
  t = Next();  // a fresh reading after a gap without IMU: the gap is reported, then fused again
  EXPECT_EQ(ekf_.Update(t.state, t.stance, base), EstimateStatus::kBadTimestep);
  t = Next();
  EXPECT_EQ(ekf_.Update(t.state, t.stance, base), EstimateStatus::kOk);
}

TEST_F(EkfInputTest, StampsThatDoNotAdvanceFail) {
  model::BaseState base;
  SyntheticTick t = Next();
  ASSERT_EQ(ekf_.Update(t.state, t.stance, base), EstimateStatus::kOk);
  SyntheticTick same = Next();
  same.state.stamp_ns = t.state.stamp_ns;
  EXPECT_EQ(ekf_.Update(same.state, same.stance, base), EstimateStatus::kBadTimestep);
  SyntheticTick gap = Next();
  gap.state.stamp_ns += 1000000000;
  EXPECT_EQ(ekf_.Update(gap.state, gap.stance, base), EstimateStatus::kBadTimestep);
  EXPECT_EQ(ekf_.counters().bad_timesteps, 2u);
}

// a real-time controller on a loaded machine skips periods: a gap up to max_dt_s (the
// safety layer's own state-gap bound) is predicted through, standing still stays put
TEST_F(EkfInputTest, AGapWithinMaxDtIsPredictedThrough) {
  model::BaseState base;
  SyntheticTick t = Next();
  ASSERT_EQ(ekf_.Update(t.state, t.stance, base), EstimateStatus::kOk);
  const Eigen::Vector3d before = base.p_world_base;
  SyntheticTick gap = Next();
  gap.state.stamp_ns = t.state.stamp_ns + 62500000;  // 62.5 ms: 25 periods missed
  EXPECT_EQ(ekf_.Update(gap.state, gap.stance, base), EstimateStatus::kOk);
  EXPECT_EQ(ekf_.counters().bad_timesteps, 0u);
  EXPECT_LT((base.p_world_base - before).norm(), 0.002);
  EXPECT_LT(base.v_world_base.norm(), 0.02);
}

TEST_F(EkfInputTest, CovariancesAreExposedAndConsistentInShape) {
  model::BaseState base;
  for (int i = 0; i < 400; ++i) {
    SyntheticTick t = Next();
    ASSERT_EQ(ekf_.Update(t.state, t.stance, base), EstimateStatus::kOk);
  }
  const EkfMatrix& P = ekf_.covariance();
  EXPECT_TRUE(P.isApprox(P.transpose(), 1e-12));
  EXPECT_GT(Eigen::SelfAdjointEigenSolver<EkfMatrix>(P).eigenvalues().minCoeff(), 0.0);
  BaseCovariance c;
  ekf_.BaseCovarianceOf(c);
  // velocity observable: small; yaw and position: no information but the start, they grow
  const EkfConfig& config = ekf_.config();
  EXPECT_LT(std::sqrt(c.v_world_base.diagonal().maxCoeff()), 0.03);
  EXPECT_GT(c.theta_base(2, 2), config.init_yaw_std_rad * config.init_yaw_std_rad);
  EXPECT_GT(c.p_world_base(0, 0), config.init_position_std_m * config.init_position_std_m);
}

TEST_F(EkfInputTest, UpdateDoesNotAllocate) {
  if (!stride::testing::kMallocCounterAvailable) GTEST_SKIP() << "malloc is owned by the sanitizer";
  std::vector<SyntheticTick> ticks;
  for (int i = 0; i < 400; ++i) ticks.push_back(Next());
  model::BaseState base;
  ASSERT_EQ(ekf_.Update(ticks[0].state, ticks[0].stance, base), EstimateStatus::kOk);
  // include the failure paths, touch-downs and lift-offs
  ticks[100].state.imu.accel_imu[0] = std::numeric_limits<double>::quiet_NaN();
  for (int i = 200; i < 260; ++i) ticks[i].stance[i % 4] = false;
  std::size_t allocations = 0;
  {
    stride::testing::MallocCounter counter;
    for (size_t i = 1; i < ticks.size(); ++i) ekf_.Update(ticks[i].state, ticks[i].stance, base);
    allocations = counter.count();
  }
  EXPECT_EQ(allocations, 0u);
  EXPECT_GT(ekf_.counters().touchdowns[0], 0u);
}

TEST(EkfStateEstimatorTest, StandsAndDoesNotAllocate) {
  // the StateEstimator the controller runs: contact estimator + EKF; the synthetic
  // robot's torques hold the stand keyframe against gravity, so all four feet load
  const model::RobotModel model(testing_util::EkfRobotPath());
  EkfStateEstimator estimator(
      model, ShippedEkfConfig(),
      LoadContactConfigFile(stride::testing::SourcePath("config/estimation/contact.yaml")).estimator);
  BaseCovariance c;
  EXPECT_FALSE(estimator.Covariance(c));
  SyntheticRobot robot(model, BaseMotion{}, Pattern::kStand);
  NoisySensors sensors(DatasheetNoise(), 9);
  model::RobotData data(model);
  std::vector<SyntheticTick> ticks;
  for (int i = 0; i < 400; ++i) {
    SyntheticTick t = robot.Step(i);
    sensors.Apply(t, SyntheticRobot::kDt);
    model::Vector12 q;
    for (int j = 0; j < 12; ++j) q[j] = t.state.q[j];
    model::SetState(model, data, t.base, q, model::Vector12::Zero());
    const model::Vector12 tau = model::GravityCompensationTorques(model, data, {true, true, true, true});
    for (int j = 0; j < 12; ++j) t.state.tau[j] = tau[j];
    ticks.push_back(t);
  }
  model::BaseState base;
  ASSERT_EQ(estimator.Update(ticks[0].state, base), EstimateStatus::kOk);
  std::size_t allocations = 0;
  EstimateStatus worst = EstimateStatus::kOk;
  {
    stride::testing::MallocCounter counter;
    for (size_t i = 1; i < ticks.size(); ++i) {
      const EstimateStatus s = estimator.Update(ticks[i].state, base);
      if (s != EstimateStatus::kOk) worst = s;
    }
    allocations = counter.count();
  }
  EXPECT_EQ(allocations, 0u);
  EXPECT_EQ(worst, EstimateStatus::kOk);
  for (int leg = 0; leg < 4; ++leg) EXPECT_TRUE(estimator.contact_estimator()->contact(leg)) << leg;
  EXPECT_LT((base.v_world_base - ticks.back().base.v_world_base).norm(), 0.01);
  EXPECT_LT((base.p_world_base - ticks.back().base.p_world_base).norm(), 0.005);
  EXPECT_TRUE(estimator.Covariance(c));
  EXPECT_GT(c.v_world_base.trace(), 0.0);
}

}  // namespace
}  // namespace stride::estimation

namespace stride::estimation {
namespace {

// At the first tick of a run no foot is in stance yet (the contact estimate has no forces
// before the first command): the estimate must still start on the ground, not 0.5 m below
// it (the planner and the map take world z from the estimate).
TEST(KinematicInertialEkfInit, WithoutStanceTheLowestFootIsOnTheGround) {
  const model::RobotModel model(testing_util::EkfRobotPath());
  SyntheticRobot robot(model, BaseMotion{}, Pattern::kStand);
  KinematicInertialEkf ekf;
  ekf.Configure(model, ShippedEkfConfig());
  SyntheticTick t = robot.Step(0);
  t.stance = {};
  model::BaseState base;
  ASSERT_EQ(ekf.Update(t.state, t.stance, base), EstimateStatus::kOk);
  EXPECT_NEAR(base.p_world_base.z(), t.base.p_world_base.z(), 1e-9);
  EXPECT_NEAR(base.p_world_base.x(), 0.0, 1e-12);
  // with the feet in stance the same height (all four on the ground here)
  KinematicInertialEkf with_stance;
  with_stance.Configure(model, ShippedEkfConfig());
  SyntheticTick s = robot.Step(0);
  ASSERT_EQ(with_stance.Update(s.state, s.stance, base), EstimateStatus::kOk);
  EXPECT_NEAR(base.p_world_base.z(), s.base.p_world_base.z(), 1e-9);
}

// An IMU without an attitude output (sim sensors `attitude: none`) reports a zero
// quaternion: roll and pitch come from gravity, yaw starts at 0.
TEST(KinematicInertialEkfInit, WithoutAttitudeOutputRollAndPitchComeFromGravity) {
  const model::RobotModel model(testing_util::EkfRobotPath());
  BaseMotion tilted;
  tilted.pitch = {0.08, 0.0, M_PI / 2, 0.0};  // constant 0.08 rad
  tilted.roll = {-0.05, 0.0, M_PI / 2, 0.0};
  tilted.yaw = {0.6, 0.0, M_PI / 2, 0.0};
  SyntheticRobot robot(model, tilted, Pattern::kStand);
  KinematicInertialEkf ekf;
  ekf.Configure(model, ShippedEkfConfig());
  SyntheticTick t = robot.Step(0);
  t.state.imu.quat_world_imu = {0, 0, 0, 0};
  model::BaseState base;
  ASSERT_EQ(ekf.Update(t.state, t.stance, base), EstimateStatus::kOk);
  const Eigen::Quaterniond q(base.quat_world_base[0], base.quat_world_base[1], base.quat_world_base[2],
                             base.quat_world_base[3]);
  const Eigen::Matrix3d R = q.toRotationMatrix();  // Rz(yaw) Ry(pitch) Rx(roll)
  EXPECT_NEAR(std::atan2(R(1, 0), R(0, 0)), 0.0, 1e-9);
  EXPECT_NEAR(-std::asin(R(2, 0)), 0.08, 1e-9);
  EXPECT_NEAR(std::atan2(R(2, 1), R(2, 2)), -0.05, 1e-9);
  // gravity direction in the base frame matches the truth exactly
  const Eigen::Vector4d& qt = t.base.quat_world_base;
  const Eigen::Vector3d z_truth = Eigen::Quaterniond(qt[0], qt[1], qt[2], qt[3]).conjugate() * Eigen::Vector3d::UnitZ();
  EXPECT_LT((q.conjugate() * Eigen::Vector3d::UnitZ() - z_truth).norm(), 1e-9);
}

}  // namespace
}  // namespace stride::estimation
