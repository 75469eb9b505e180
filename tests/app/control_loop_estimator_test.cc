// The control loop on the proprioceptive EKF (estimation.estimator: ekf) with a fake HAL
// that gives what a standing robot measures: the synthetic truth of tests/estimation
// (inverse kinematics of the stand, an ideal IMU at the model's imu site) with datasheet
// noise, and the joint torques that hold the stand (gravity compensation), so the
// contact estimator sees four feet down. The faults: the IMU stops updating, returns NaN,
// or the estimate diverges (every stance foot's innovation beyond the gate for
// ekf.divergence_time_s); each latches the safe damped state with its reason in the
// summary (estimator_summary.h). Also: the loop on the EKF does not allocate, and depth
// frames fused through the runtime grow the map's variances by the EKF's uncertainty.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <limits>
#include <vector>

#include "app/control_loop.h"
#include "app/controller_runtime.h"
#include "app/estimator_summary.h"
#include "common/json_file.h"
#include "estimation/ekf_fixture.h"
#include "estimation/ekf_state_estimator.h"
#include "estimation/ekf_synthetic.h"
#include "test_support/ground_camera.h"
#include "test_support/malloc_counter.h"
#include "test_support/test_paths.h"

namespace stride::app {
namespace {

namespace ground_camera = ::stride::testing::ground_camera;

using estimation::testing_util::BaseMotion;
using estimation::testing_util::DatasheetNoise;
using estimation::testing_util::NoisySensors;
using estimation::testing_util::Pattern;
using estimation::testing_util::SensorNoise;
using estimation::testing_util::SyntheticRobot;
using estimation::testing_util::SyntheticTick;

// The standing robot's measurements, tick by tick (k = 0, 1, ...; stamps 2.5 ms apart).
class StandingRobot {
 public:
  explicit StandingRobot(const model::RobotModel& model)
      : model_(model), data_(model), robot_(model, BaseMotion{}, Pattern::kStand), sensors_(DatasheetNoise(), 3) {}
  SyntheticTick Next() {
    SyntheticTick t = robot_.Step(k_++);
    sensors_.Apply(t, SyntheticRobot::kDt);
    Hold(t);
    return t;
  }
  // the torques that hold the base on the four feet at the measured joints
  void Hold(SyntheticTick& t) {
    model::Vector12 q;
    for (int j = 0; j < hal::kNumJoints; ++j) q[j] = t.state.q[j];
    model::SetState(model_, data_, t.base, q, model::Vector12::Zero());
    const model::Vector12 tau = model::GravityCompensationTorques(model_, data_, t.stance);
    for (int j = 0; j < hal::kNumJoints; ++j) t.state.tau[j] = tau[j];
  }
  std::int64_t ticks() const { return k_; }

 private:
  const model::RobotModel& model_;
  model::RobotData data_;
  SyntheticRobot robot_;
  NoisySensors sensors_;
  std::int64_t k_ = 0;
};

class ControlLoopEstimatorTest : public ::testing::Test {
 protected:
  ControlLoopEstimatorTest()
      : config_(LoadControllerConfig(testing::SourcePath("config/controller/default.yaml"))),
        model_(testing::SourcePath(config_.model)) {}

  // runs `ticks` good ticks; the loop must not latch meanwhile
  void Stand(ControlLoop& loop, StandingRobot& robot, int ticks) {
    for (int i = 0; i < ticks; ++i) {
      loop.Tick(robot.Next().state, command_);
      ASSERT_FALSE(loop.safety().latched()) << "tick " << robot.ticks() << ": " << ToString(loop.safety().reason())
                                            << " / " << estimation::ToString(loop.last_estimate_failure());
    }
    ASSERT_EQ(command_.mode[0], hal::DriveMode::kPdTorque);
  }
  static bool AllDamping(const hal::JointCommand& c) {
    for (const hal::DriveMode m : c.mode) {
      if (m != hal::DriveMode::kDamping) return false;
    }
    return true;
  }
  nlohmann::ordered_json Summary(const ControlLoop& loop) const {
    nlohmann::ordered_json j;
    AddEstimatorSummary(loop, j);
    return j;
  }

  ControllerConfig config_;
  model::RobotModel model_;
  hal::JointCommand command_;
};

TEST_F(ControlLoopEstimatorTest, TheLoopRunsOnTheEkf) {
  ASSERT_EQ(config_.estimation.estimator, "ekf");
  ControlLoop loop(config_, model_, STRIDE_SOURCE_DIR);
  StandingRobot robot(model_);
  Stand(loop, robot, 400);
  ASSERT_NE(dynamic_cast<const estimation::EkfStateEstimator*>(&loop.estimator()), nullptr);
  // the estimate is the truth's (the EKF's world frame starts at the truth's x, y = 0)
  const SyntheticTick truth = robot.Next();
  loop.Tick(truth.state, command_);
  EXPECT_LT(std::abs(loop.base().p_world_base.z() - truth.base.p_world_base.z()), 0.02);
  EXPECT_LT(loop.base().v_world_base.norm(), 0.01);
  const nlohmann::ordered_json j = Summary(loop);
  EXPECT_EQ(j["estimator"], "ekf");
  EXPECT_EQ(j["estimator_last_failure"], "ok");
  EXPECT_EQ(j["estimator_updates"].get<std::uint64_t>(), 400u);  // the first tick initialised
  EXPECT_EQ(j["estimator_divergences"].get<std::uint64_t>(), 0u);
  EXPECT_EQ(j["estimator_position_std_m"].size(), 3u);
}

// the IMU stops updating (a hung sensor or driver): its readings repeat bit for bit;
// after ekf.imu_stale_ticks of them the estimate fails, the loop damps every drive and
// latches for good (no_state_estimate, not recoverable) with the reason imu_stale
TEST_F(ControlLoopEstimatorTest, AnImuThatStopsUpdatingLatchesTheSafeStateWithItsReason) {
  ControlLoop loop(config_, model_, STRIDE_SOURCE_DIR);
  StandingRobot robot(model_);
  Stand(loop, robot, 400);
  const hal::ImuReading frozen = robot.Next().state.imu;
  const int stale_ticks =
      estimation::LoadEkfConfigFile(testing::SourcePath(config_.estimation.ekf_config)).imu_stale_ticks;
  int latched_after = -1;
  for (int i = 1; i <= 2 * stale_ticks && latched_after < 0; ++i) {
    SyntheticTick t = robot.Next();
    t.state.imu = frozen;  // the joints go on
    loop.Tick(t.state, command_);
    if (loop.safety().latched()) latched_after = i;
  }
  EXPECT_GE(latched_after, stale_ticks - 1);
  EXPECT_LE(latched_after, stale_ticks + 1);
  EXPECT_EQ(loop.safety().reason(), SafetyReason::kNoEstimate);
  EXPECT_EQ(loop.last_estimate_failure(), estimation::EstimateStatus::kImuStale);
  EXPECT_TRUE(AllDamping(command_));
  EXPECT_FALSE(IsRecoverable(loop.safety().reason()));
  // the IMU comes back: still latched (restart the controller), still damping
  loop.RequestRecover();
  loop.Tick(robot.Next().state, command_);
  EXPECT_TRUE(loop.safety().latched());
  EXPECT_TRUE(AllDamping(command_));
  const nlohmann::ordered_json j = Summary(loop);
  EXPECT_EQ(j["estimator_last_failure"], "imu_stale");
  EXPECT_GE(j["estimator_imu_stale"].get<std::uint64_t>(), 1u);
}

// a NaN from the IMU: the state is not finite, the loop damps and latches at once
// (non_finite_state) before the estimator sees it; the filter keeps its last estimate
TEST_F(ControlLoopEstimatorTest, ANanFromTheImuLatchesTheSafeStateAtOnce) {
  for (int field = 0; field < 3; ++field) {
    ControlLoop loop(config_, model_, STRIDE_SOURCE_DIR);
    StandingRobot robot(model_);
    Stand(loop, robot, 200);
    SyntheticTick t = robot.Next();
    const double nan = std::numeric_limits<double>::quiet_NaN();
    if (field == 0) t.state.imu.gyro_imu[1] = nan;
    if (field == 1) t.state.imu.accel_imu[2] = nan;
    if (field == 2) t.state.imu.quat_world_imu[0] = nan;
    loop.Tick(t.state, command_);
    EXPECT_TRUE(loop.safety().latched()) << field;
    EXPECT_EQ(loop.safety().reason(), SafetyReason::kNonFiniteState) << field;
    EXPECT_STREQ(loop.recover_blocker(), "the state is not finite");
    EXPECT_TRUE(AllDamping(command_));
    // the first tick initialised, 199 updates; the NaN never reached the filter
    EXPECT_EQ(Summary(loop)["estimator_updates"].get<std::uint64_t>(), 199u);
  }
}

// every leg's knee reads 0.3 rad more from tick 400 on (a calibration jump): no foot agrees
// with the filter any more, every measurement is rejected; after ekf.divergence_time_s the
// estimator reports the divergence (counted once), the loop damps and latches with the
// reason diverged
TEST_F(ControlLoopEstimatorTest, ADivergingEstimateIsDetectedCountedAndLatches) {
  ControlLoop loop(config_, model_, STRIDE_SOURCE_DIR);
  StandingRobot robot(model_);
  Stand(loop, robot, 400);
  const double divergence_s =
      estimation::LoadEkfConfigFile(testing::SourcePath(config_.estimation.ekf_config)).divergence_time_s;
  const int expected = static_cast<int>(std::lround(divergence_s / SyntheticRobot::kDt));
  int latched_after = -1;
  for (int i = 1; i <= 2 * expected && latched_after < 0; ++i) {
    SyntheticTick t = robot.Next();
    for (int leg = 0; leg < hal::kNumLegs; ++leg) t.state.q[3 * leg + 2] += 0.3;
    robot.Hold(t);  // the contact estimator still sees the feet loaded
    loop.Tick(t.state, command_);
    if (loop.safety().latched()) latched_after = i;
  }
  EXPECT_GE(latched_after, expected - 2);
  EXPECT_LE(latched_after, expected + 2);
  EXPECT_EQ(loop.safety().reason(), SafetyReason::kNoEstimate);
  EXPECT_EQ(loop.last_estimate_failure(), estimation::EstimateStatus::kDiverged);
  EXPECT_TRUE(AllDamping(command_));
  const nlohmann::ordered_json j = Summary(loop);
  EXPECT_EQ(j["estimator_last_failure"], "diverged");
  EXPECT_EQ(j["estimator_divergences"].get<std::uint64_t>(), 1u);
  std::uint64_t rejected = 0;
  for (const auto& n : j["estimator_gate_rejections"]) rejected += n.get<std::uint64_t>();
  EXPECT_GE(rejected, 4u * static_cast<std::uint64_t>(expected - 2));
}

TEST_F(ControlLoopEstimatorTest, TicksOnTheEkfDoNotAllocate) {
  if (!testing::kMallocCounterAvailable) GTEST_SKIP() << "malloc is owned by the sanitizer";
  ControlLoop loop(config_, model_, STRIDE_SOURCE_DIR);
  StandingRobot robot(model_);
  std::vector<SyntheticTick> ticks;
  for (int i = 0; i < 300; ++i) ticks.push_back(robot.Next());
  for (int i = 0; i < 10; ++i) loop.Tick(ticks[i].state, command_);
  std::size_t allocations = 0;
  {
    testing::MallocCounter counter;
    for (int i = 10; i < 300; ++i) loop.Tick(ticks[i].state, command_);
    allocations = counter.count();
  }
  EXPECT_EQ(allocations, 0u);
  EXPECT_FALSE(loop.safety().latched());
  EXPECT_EQ(loop.estimate_history().size(), estimation::kEstimateHistoryCapacity);
  estimation::BaseCovariance covariance;
  EXPECT_TRUE(loop.estimator().Covariance(covariance));
}

// The HAL of the standing robot for the runtime, with a depth frame of the ground every 27
// states (15 Hz), rendered at the true pose of its exposure.
class StandingHal final : public hal::RobotInterface {
 public:
  StandingHal(const model::RobotModel& model, int states)
      : robot_(model), states_(states), header_(ground_camera::FrontCameraHeader()) {}
  hal::HalStatus ReadState(hal::RobotState& state, std::int64_t) override {
    if (reads_ == states_) return hal::HalStatus::kShutdown;
    ++reads_;
    tick_ = robot_.Next();
    state = tick_.state;
    return hal::HalStatus::kOk;
  }
  void WriteCommand(const hal::JointCommand&) override {}
  bool ReadDepthFrame(hal::DepthFrameHeader& header, float* pixels) override {
    if (reads_ % 27 != 0 || reads_ == last_frame_) return false;
    last_frame_ = reads_;
    header = header_;
    header.sequence = ++frames;
    header.stamp_ns = tick_.state.stamp_ns;
    const model::BaseState& b = tick_.base;
    ground_camera::RenderGroundDepth(
        header, b.p_world_base,
        Eigen::Quaterniond(b.quat_world_base[0], b.quat_world_base[1], b.quat_world_base[2], b.quat_world_base[3]), 0.0,
        pixels);
    return true;
  }
  std::uint64_t depth_frames_dropped() const override { return 0; }
  bool is_lockstep() const override { return true; }
  const char* name() const override { return "standing"; }
  std::uint64_t frames = 0;

 private:
  StandingRobot robot_;
  int states_;
  int reads_ = 0, last_frame_ = -1;
  SyntheticTick tick_;
  hal::DepthFrameHeader header_;
};

// Through the runtime: each frame after the first adds the EKF's position variance growth
// since the previous frame to the map (standing, the position is unobservable: its
// variance grows with the feet's random walk), and the summary says so.
TEST_F(ControlLoopEstimatorTest, DepthFramesOnTheEkfGrowTheMapsVariances) {
  ControllerRuntime runtime(config_, model_, STRIDE_SOURCE_DIR, {}, nullptr);
  StandingHal hal(model_, 1200);
  runtime.Run(hal, nullptr);
  runtime.Finish();
  ASSERT_FALSE(runtime.loop().safety().latched());
  const PerceptionStats& p = runtime.perception().stats();
  ASSERT_EQ(p.frames_fused, hal.frames);
  EXPECT_EQ(p.motion_updates, hal.frames - 1);
  estimation::BaseCovariance end;
  ASSERT_TRUE(runtime.loop().estimator().Covariance(end));
  EXPECT_GT(p.motion_variance_z_m2, 0.0);
  // the growth summed frame to frame is at least the net growth since the first frame
  // (the first frame's variance is above the EKF's initial 1e-6 m^2)
  EXPECT_LT(p.motion_variance_z_m2, end.p_world_base(2, 2));
  const auto dir = std::filesystem::temp_directory_path() / "stride_runtime_ekf_map";
  std::filesystem::remove_all(dir);
  runtime.WriteSummary(dir.string(), hal, {});
  const nlohmann::json j = common::ReadJsonFile((dir / "controller_summary.json").string());
  EXPECT_EQ(j["estimator"].get<std::string>(), "ekf");
  EXPECT_EQ(j["map_motion_updates"].get<std::uint64_t>(), hal.frames - 1);
  EXPECT_DOUBLE_EQ(j["map_motion_variance_z_m2"].get<double>(), p.motion_variance_z_m2);
  EXPECT_EQ(j["depth_frames_without_estimate"].get<std::uint64_t>(), 0u);
  EXPECT_EQ(j["depth_frames_ahead_of_estimate"].get<std::uint64_t>(), 0u);
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace stride::app
