// stride-sim's world behind emulated EtherCAT slaves, driven by the controller's own
// `ethercat` backend (EthercatRobot) over the in-process loopback link: each cyclic
// frame moves the world exactly one SimWorld::Step with the command the master wrote
// (checked against a second world stepped directly: MuJoCo's own dynamics), the state
// that comes back is the world's at the end of that period with the simulated time as
// its stamp, the bus config's signs and offsets are undone on the way back, and a
// silent master leaves the drives to their sync-manager watchdog.
#include "sim/ethercat_bridge.h"

#include <gtest/gtest.h>

#include <cmath>

#include "hal/ethercat/check_bus.h"
#include "hal/ethercat/ethercat_robot.h"
#include "hal/ethercat/loopback_link.h"
#include "terrain_scenes/scene_generator.h"
#include "test_support/test_paths.h"

namespace stride::sim {
namespace {

using hal::ethercat::BusConfig;
using hal::ethercat::EthercatOptions;
using hal::ethercat::EthercatRobot;
using hal::ethercat::StampClock;

std::string FlatScene() {
  scenes::SceneParams p;
  p.type = scenes::TerrainType::kFlat;
  return scenes::WriteScene(p, testing::ScratchDir(), testing::SourcePath("models/anymal/anymal.xml"));
}

// the world, its slaves and the controller's backend on them, brought up to OP
struct Bench {
  explicit Bench(const BusConfig& config = hal::ethercat::StrideRobotBusConfig(), bool lockstep = true)
      : world(FlatScene(), WorldOptions{}) {
    world.SetInitialPose(scenario::InitialPose{});
    bridge = std::make_unique<EthercatBridge>(world, config, kKdDamping);
    if (lockstep) bridge->bus().set_lockstep_plant(bridge.get());
    EthercatOptions options;
    options.lockstep = true;
    options.stamps = StampClock::kDistributedClock;
    robot =
        std::make_unique<EthercatRobot>(std::make_unique<hal::ethercat::LoopbackLink>(bridge->bus()), config, options);
    robot->BringUp();
  }
  static constexpr double kKdDamping = 2.0;
  SimWorld world;
  std::unique_ptr<EthercatBridge> bridge;
  std::unique_ptr<EthercatRobot> robot;
};

// a PD command around the stand keyframe with a feed-forward: every field matters
hal::JointCommand PdCommand(const hal::RobotState& s, double phase) {
  hal::JointCommand c;
  c.mode.fill(hal::DriveMode::kPdTorque);
  for (int j = 0; j < hal::kNumJoints; ++j) {
    c.q_des[j] = s.q[j] + 0.05 * std::sin(phase + j);
    c.qd_des[j] = 0.1 * std::cos(phase + j);
    c.tau_ff[j] = 2.0 * std::sin(0.5 * phase + j);
    c.kp[j] = 120.0 + j;
    c.kd[j] = 2.5;
  }
  return c;
}

// the command as it crossed the wire (binary32 fields), in joint units
hal::JointCommand AsOnTheWire(const hal::JointCommand& c) {
  hal::JointCommand w = c;
  for (int j = 0; j < hal::kNumJoints; ++j) {
    w.q_des[j] = static_cast<float>(c.q_des[j]);
    w.qd_des[j] = static_cast<float>(c.qd_des[j]);
    w.tau_ff[j] = static_cast<float>(c.tau_ff[j]);
    w.kp[j] = static_cast<float>(c.kp[j]);
    w.kd[j] = static_cast<float>(c.kd[j]);
  }
  return w;
}

TEST(EthercatBridge, EachCyclicFrameIsOneStepWithTheCommandTheMasterWrote) {
  Bench b;
  SimWorld reference(FlatScene(), WorldOptions{});
  reference.SetInitialPose(scenario::InitialPose{});
  const mjModel* m = b.world.model();
  hal::RobotState s;
  ASSERT_EQ(b.robot->ReadState(s, 0), hal::HalStatus::kOk);
  for (int k = 0; k < 40; ++k) {
    // the state that came back is the world's now, stamped with the simulated time
    EXPECT_EQ(s.stamp_ns, std::llround(b.world.time() * 1e9)) << k;
    hal::RobotState truth;
    b.world.FillState(truth);
    for (int j = 0; j < hal::kNumJoints; ++j) {
      EXPECT_EQ(s.q[j], static_cast<float>(truth.q[j])) << k << " " << j;
      EXPECT_EQ(s.qd[j], static_cast<float>(truth.qd[j])) << k << " " << j;
      EXPECT_EQ(s.tau[j], static_cast<float>(truth.tau[j])) << k << " " << j;
    }
    EXPECT_EQ(s.imu.gyro_imu[1], static_cast<float>(truth.imu.gyro_imu[1]));
    EXPECT_FALSE(s.truth.valid);
    const hal::JointCommand command = PdCommand(s, 0.3 * k);
    b.robot->WriteCommand(command);
    // the reference: the same world state stepped once, directly, with that command
    mj_copyData(reference.data(), m, b.world.data());
    ASSERT_EQ(reference.Step(AsOnTheWire(command), reference.time()), StepStatus::kOk);
    const std::uint64_t periods = b.bridge->periods();
    ASSERT_EQ(b.robot->ReadState(s, 0), hal::HalStatus::kOk);
    ASSERT_EQ(b.bridge->periods(), periods + 1) << "one cyclic frame, one period";
    for (int i = 0; i < m->nq; ++i) ASSERT_EQ(b.world.data()->qpos[i], reference.data()->qpos[i]) << k << " " << i;
    for (int i = 0; i < m->nv; ++i) ASSERT_EQ(b.world.data()->qvel[i], reference.data()->qvel[i]) << k << " " << i;
  }
  EXPECT_EQ(b.bridge->bus().counters().lockstep_periods, b.bridge->periods());
  EXPECT_EQ(b.bridge->WatchdogJoints(), 0);
}

TEST(EthercatBridge, BringUpFramesDoNotMoveTheWorldOnlyItsCyclicFramesDo) {
  Bench b;
  // SAFE-OP / OP / enable cycles advanced it; the hundreds of register frames did not
  const std::uint64_t after_bring_up = b.bridge->periods();
  EXPECT_GT(after_bring_up, 0u);
  EXPECT_LT(after_bring_up, 40u);
  EXPECT_GT(b.bridge->bus().counters().frames, 10 * after_bring_up);
  EXPECT_NEAR(b.world.time(), after_bring_up * WorldOptions{}.control_period_s, 1e-12);
  hal::ethercat::LoopbackLink probe(b.bridge->bus());
  EXPECT_TRUE(hal::ethercat::CheckBus(probe, hal::ethercat::StrideRobotBusConfig()).ok);
  EXPECT_EQ(b.bridge->periods(), after_bring_up) << "--check-bus moved the world";
}

TEST(EthercatBridge, SignsOffsetsAndBusOrderAreUndoneOnBothWays) {
  // the IMU first, the drives in reverse joint order, some reversed and offset
  BusConfig config = hal::ethercat::StrideRobotBusConfig();
  std::vector<hal::ethercat::BusSlaveConfig> slaves = {config.slaves.back()};
  for (int n = hal::kNumJoints - 1; n >= 0; --n) slaves.push_back(config.slaves[n]);
  slaves[1].sign = -1.0;  // RH_KFE
  slaves[1].offset_rad = 0.2;
  slaves[5].sign = -1.0;  // LH_KFE
  slaves[7].offset_rad = -0.1;
  config.slaves = slaves;
  Bench b(config);
  hal::RobotState s, truth;
  ASSERT_EQ(b.robot->ReadState(s, 0), hal::HalStatus::kOk);
  b.world.FillState(truth);
  for (int j = 0; j < hal::kNumJoints; ++j) {
    EXPECT_NEAR(s.q[j], truth.q[j], 1e-6) << j;
    EXPECT_NEAR(s.qd[j], truth.qd[j], 1e-5) << j;
    EXPECT_NEAR(s.tau[j], truth.tau[j], 1e-4) << j;
  }
  const hal::JointCommand command = PdCommand(s, 1.0);
  b.robot->WriteCommand(command);
  ASSERT_EQ(b.robot->ReadState(s, 0), hal::HalStatus::kOk);
  const hal::JointCommand applied = b.bridge->AppliedCommand();
  for (int j = 0; j < hal::kNumJoints; ++j) {
    EXPECT_EQ(applied.mode[j], hal::DriveMode::kPdTorque) << j;
    EXPECT_NEAR(applied.q_des[j], command.q_des[j], 1e-6) << j;
    EXPECT_NEAR(applied.qd_des[j], command.qd_des[j], 1e-6) << j;
    EXPECT_NEAR(applied.tau_ff[j], command.tau_ff[j], 1e-6) << j;
    EXPECT_NEAR(applied.kp[j], command.kp[j], 1e-4) << j;
  }
}

// real time: the frame goes back with the state of its arrival, the period runs after it
TEST(EthercatBridge, FreeRunningFramesReturnTheStateOfTheirArrivalAndThePeriodFollows) {
  Bench b(hal::ethercat::StrideRobotBusConfig(), /*lockstep=*/false);
  EXPECT_EQ(b.bridge->periods(), 0u) << "without the plant no frame moves the world";
  SimWorld reference(FlatScene(), WorldOptions{});
  reference.SetInitialPose(scenario::InitialPose{});
  hal::RobotState s, truth;
  ASSERT_EQ(b.robot->ReadState(s, 0), hal::HalStatus::kOk);
  const hal::JointCommand command = PdCommand(s, 0.7);
  b.robot->WriteCommand(command);
  ASSERT_EQ(b.robot->ReadState(s, 0), hal::HalStatus::kOk);  // the frame that carries it
  b.world.FillState(truth);
  EXPECT_EQ(s.stamp_ns, 0);
  EXPECT_EQ(s.q[4], static_cast<float>(truth.q[4]));
  mj_copyData(reference.data(), b.world.model(), b.world.data());
  b.bridge->AdvancePeriod(b.bridge->bus());
  ASSERT_EQ(reference.Step(AsOnTheWire(command), reference.time()), StepStatus::kOk);
  for (int i = 0; i < b.world.model()->nq; ++i) ASSERT_EQ(b.world.data()->qpos[i], reference.data()->qpos[i]) << i;
  ASSERT_EQ(b.robot->ReadState(s, 0), hal::HalStatus::kOk);
  EXPECT_EQ(s.stamp_ns, 2500000) << "the next frame sees the period's end";
}

TEST(EthercatBridge, ASilentMasterLeavesTheDrivesToTheirWatchdog) {
  Bench b;
  hal::RobotState s;
  for (int k = 0; k < 5; ++k) {
    ASSERT_EQ(b.robot->ReadState(s, 0), hal::HalStatus::kOk);
    b.robot->WriteCommand(PdCommand(s, 0.0));
  }
  ASSERT_EQ(b.robot->ReadState(s, 0), hal::HalStatus::kOk);
  const double silent_from = b.world.time();
  // the bus config's watchdog: 100 ms of simulated time without outputs
  while (b.world.time() - silent_from < 0.099) {
    b.bridge->AdvanceWithoutFrame();
    ASSERT_EQ(b.bridge->WatchdogJoints(), 0) << "tripped early at " << b.world.time() - silent_from;
    EXPECT_EQ(b.bridge->AppliedCommand().mode[4], hal::DriveMode::kPdTorque);
  }
  for (int k = 0; k < 4; ++k) b.bridge->AdvanceWithoutFrame();
  EXPECT_EQ(b.bridge->WatchdogJoints(), hal::kNumJoints);
  EXPECT_EQ(b.bridge->watchdog_trips(), static_cast<std::uint64_t>(hal::kNumJoints));
  const hal::JointCommand applied = b.bridge->AppliedCommand();
  for (int j = 0; j < hal::kNumJoints; ++j) {
    EXPECT_EQ(applied.mode[j], hal::DriveMode::kDamping) << j;
    EXPECT_NEAR(applied.kd[j], Bench::kKdDamping, 1e-6) << j;
  }
  // the world damps: the torque a joint gets is -kd qd (the sim's drive model)
  b.bridge->AdvanceWithoutFrame();
  hal::RobotState truth;
  b.world.FillState(truth);
  EXPECT_EQ(truth.drive_status[2], hal::DriveStatus::kOk);
  EXPECT_NEAR(truth.tau[2], -Bench::kKdDamping * truth.qd[2], 0.5);
}

}  // namespace
}  // namespace stride::sim
