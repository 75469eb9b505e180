// The `ethercat` HAL backend over the loopback bus: the RobotState / JointCommand
// mapping (signs, offsets), the CiA 402 enable and fault-reset walk, the stale-input
// and error policy, and no allocation in ReadState / WriteCommand.
#include "hal/ethercat/ethercat_robot.h"

#include <gtest/gtest.h>

#include <cerrno>
#include <cmath>
#include <vector>

#include "config/strict_yaml.h"
#include "hal/ethercat/emulator/emulated_bus.h"
#include "hal/ethercat/loopback_link.h"
#include "hal/shm_transport.h"
#include "test_support/malloc_counter.h"

namespace stride::hal::ethercat {
namespace {

struct Robot {
  std::unique_ptr<emulator::EmulatedBus> bus = emulator::EmulatedBus::MakeStrideRobot();
  std::unique_ptr<EthercatRobot> robot;
  LoopbackLink* link = nullptr;

  explicit Robot(BusConfig config = StrideRobotBusConfig()) {
    bus->set_manual_time_ns(0);
    auto loopback = std::make_unique<LoopbackLink>(*bus);
    link = loopback.get();
    config.state_timeout_ms = 50;
    EthercatOptions options;
    options.lockstep = true;
    options.kd_damping = 3.0;
    robot = std::make_unique<EthercatRobot>(std::move(loopback), config, options);
    robot->BringUp();
  }
};

TEST(EthercatRobot, BringUpEnablesEveryDrive) {
  Robot r;
  for (int j = 0; j < kNumJoints; ++j) {
    EXPECT_EQ(r.bus->drive(j).state(), cia402::State::kOperationEnabled) << j;
    EXPECT_TRUE(r.robot->enabler(j).enabled());
  }
  EXPECT_STREQ(r.robot->name(), "ethercat");
  EXPECT_TRUE(r.robot->is_lockstep());
}

TEST(EthercatRobot, StateAndCommandMapSignsAndOffsets) {
  BusConfig config = StrideRobotBusConfig();
  config.slaves[2].sign = -1.0;
  config.slaves[2].offset_rad = 0.1;
  Robot r(config);
  r.bus->drive(2).set_plant(0.3, 2.0);
  r.bus->drive(5).set_plant(-0.7, 0.25);
  ImuReading imu;
  imu.quat_world_imu = {0, 1, 0, 0};
  imu.accel_imu = {0, 0, 9.81};
  r.bus->imu().set_reading(imu);
  RobotState s;
  ASSERT_EQ(r.robot->ReadState(s, 0), HalStatus::kOk);
  EXPECT_NEAR(s.q[2], -0.3 + 0.1, 1e-6);  // q_joint = sign q_drive + offset
  EXPECT_NEAR(s.qd[2], -2.0, 1e-6);
  EXPECT_NEAR(s.q[5], -0.7, 1e-6);
  EXPECT_NEAR(s.qd[5], 0.25, 1e-6);
  EXPECT_NEAR(s.imu.quat_world_imu[1], 1.0, 1e-7);
  EXPECT_NEAR(s.imu.accel_imu[2], 9.81, 1e-5);
  EXPECT_EQ(s.truth.valid, 0);
  EXPECT_EQ(s.sequence, 1u);
  // the damping commanded before the first command: tau = -kd qd with kd = 3 (drive frame)
  EXPECT_NEAR(s.tau[5], -3.0 * 0.25, 1e-6);

  JointCommand c = MakeDampingCommand(1, s.sequence, 3.0);
  c.mode[2] = DriveMode::kPdTorque;
  c.q_des[2] = 0.5;
  c.qd_des[2] = 1.0;
  c.tau_ff[2] = 4.0;
  c.kp[2] = 20.0;
  c.kd[2] = 0.5;
  r.robot->WriteCommand(c);
  ASSERT_EQ(r.robot->ReadState(s, 0), HalStatus::kOk);
  const auto& applied = r.bus->drive(2).applied();
  EXPECT_EQ(applied.mode, DriveMode::kPdTorque);
  EXPECT_FLOAT_EQ(applied.q_des, static_cast<float>((0.5 - 0.1) * -1.0));
  EXPECT_FLOAT_EQ(applied.qd_des, -1.0f);
  EXPECT_FLOAT_EQ(applied.tau_ff, -4.0f);
  EXPECT_FLOAT_EQ(applied.kp, 20.0f);
  EXPECT_FLOAT_EQ(applied.kd, 0.5f);
  EXPECT_EQ(r.bus->drive(3).applied().mode, DriveMode::kDamping);
  EXPECT_FLOAT_EQ(r.bus->drive(3).applied().kd, 3.0f);
}

TEST(EthercatRobot, UnknownModeOrNonFiniteCommandGoesOutAsDamping) {
  Robot r;
  RobotState s;
  r.robot->ReadState(s, 0);
  JointCommand c = MakeDampingCommand(1, s.sequence, 3.0);
  c.mode.fill(DriveMode::kPdTorque);
  c.mode[7] = static_cast<DriveMode>(9);
  r.robot->WriteCommand(c);
  r.robot->ReadState(s, 0);
  EXPECT_EQ(r.bus->drive(0).applied().mode, DriveMode::kDamping);
  c.mode[7] = DriveMode::kPdTorque;
  c.q_des[1] = std::nan("");
  r.robot->WriteCommand(c);
  r.robot->ReadState(s, 0);
  EXPECT_EQ(r.bus->drive(0).applied().mode, DriveMode::kDamping);
  EXPECT_EQ(r.robot->counters().commands_blocked, 2u);
}

TEST(EthercatRobot, MissedCyclesHoldTheInputsThenBecomeAnError) {
  Robot r;  // max_consecutive_misses 3
  r.bus->drive(0).set_plant(0.4, 0.0);
  RobotState s;
  ASSERT_EQ(r.robot->ReadState(s, 0), HalStatus::kOk);
  const std::int64_t stamp = s.stamp_ns;
  r.bus->drive(0).set_plant(0.9, 0.0);
  r.bus->DropNextFrames(3);
  for (int miss = 1; miss <= 2; ++miss) {
    ASSERT_EQ(r.robot->ReadState(s, 0), HalStatus::kOk) << miss;
    EXPECT_EQ(s.sequence, 1u + miss);
    EXPECT_EQ(s.stamp_ns, stamp);  // the measurement is the old one
    EXPECT_NEAR(s.q[0], 0.4, 1e-6);
    EXPECT_EQ(s.drive_status[0], DriveStatus::kNoData);
  }
  EXPECT_EQ(r.robot->ReadState(s, 0), HalStatus::kError);
  EXPECT_EQ(r.robot->error_number(), ETIMEDOUT);
  EXPECT_EQ(r.robot->ethercat_counters().stale_cycles, 3u);
  EXPECT_EQ(r.robot->ethercat_counters().bus.lost_frames, 3u);
  EXPECT_EQ(r.robot->counters().link_errors, 3u);
  // a fresh cycle recovers the state (the controller has latched by then)
  ASSERT_EQ(r.robot->ReadState(s, 0), HalStatus::kOk);
  EXPECT_NEAR(s.q[0], 0.9, 1e-6);
  EXPECT_EQ(s.drive_status[0], DriveStatus::kOk);
}

TEST(EthercatRobot, LinkDownBecomesAnErrorAfterTheMisses) {
  Robot r;
  RobotState s;
  r.link->set_link_down(true);
  EXPECT_EQ(r.robot->ReadState(s, 0), HalStatus::kOk);
  EXPECT_EQ(r.robot->ReadState(s, 0), HalStatus::kOk);
  EXPECT_EQ(r.robot->ReadState(s, 0), HalStatus::kError);
  EXPECT_EQ(r.robot->error_number(), ENETDOWN);
  EXPECT_EQ(r.robot->ethercat_counters().bus.link_down, 3u);
}

TEST(EthercatRobot, DriveFaultIsReportedHeldAndResetOnlyOnRequest) {
  Robot r;
  RobotState s;
  r.bus->drive(4).InjectFault();
  for (int i = 0; i < 10; ++i) ASSERT_EQ(r.robot->ReadState(s, 0), HalStatus::kOk);
  EXPECT_EQ(s.drive_status[4], DriveStatus::kDriveFault);
  EXPECT_EQ(s.drive_status[3], DriveStatus::kOk);
  EXPECT_EQ(r.bus->drive(4).state(), cia402::State::kFault);  // not reset by itself
  EXPECT_EQ(r.bus->drive(4).applied().mode, DriveMode::kDisabled);
  EXPECT_EQ(r.robot->ethercat_counters().drive_faults, 1u);
  r.robot->RequestFaultReset();
  for (int i = 0; i < 12; ++i) r.robot->ReadState(s, 0);
  EXPECT_EQ(r.bus->drive(4).counters().fault_resets, 1u);
  EXPECT_EQ(r.bus->drive(4).state(), cia402::State::kOperationEnabled);
  EXPECT_EQ(s.drive_status[4], DriveStatus::kOk);
  EXPECT_EQ(r.robot->ethercat_counters().drive_faults, 1u);
}

TEST(EthercatRobot, SlaveLeavingOpAndWrongWkcAndCorruptionAreMisses) {
  Robot r;
  RobotState s;
  r.bus->esc(12).ForceState(AlState::kSafeOp, al_code::kUnspecified);
  EXPECT_EQ(r.robot->ReadState(s, 0), HalStatus::kOk);
  EXPECT_EQ(s.drive_status[0], DriveStatus::kNoData);
  EXPECT_EQ(r.robot->error_number(), EREMOTEIO);
  r.bus->CorruptNextFrame();
  EXPECT_EQ(r.robot->ReadState(s, 0), HalStatus::kOk);
  EXPECT_EQ(r.robot->ReadState(s, 0), HalStatus::kError);  // third miss in a row (IMU still SAFE-OP)
  const EthercatCounters c = r.robot->ethercat_counters();
  EXPECT_EQ(c.bus.slave_state_errors, 2u);
  EXPECT_EQ(c.bus.corrupted_frames, 1u);
}

TEST(EthercatRobot, RealTimeModePacesCyclesOnTheMonotonicClock) {
  auto bus = emulator::EmulatedBus::MakeStrideRobot();
  EthercatOptions options;
  options.lockstep = false;
  options.period_ns = 2000000;
  EthercatRobot robot(std::make_unique<LoopbackLink>(*bus), StrideRobotBusConfig(), options);
  robot.BringUp();
  EXPECT_FALSE(robot.is_lockstep());
  RobotState s;
  robot.ReadState(s, 0);  // sets the phase
  const std::int64_t t0 = MonotonicNowNs();
  for (int i = 0; i < 10; ++i) ASSERT_EQ(robot.ReadState(s, 0), HalStatus::kOk);
  // only a lower bound: the machine is shared, wake-ups can be late but never early
  EXPECT_GE(MonotonicNowNs() - t0, 10 * options.period_ns - 100000);
}

// the runtime writes the damping command last: it reaches the drives before the backend goes
TEST(EthercatRobot, TheLastWrittenCommandGoesOutWhenTheBackendCloses) {
  auto bus = emulator::EmulatedBus::MakeStrideRobot();
  bus->set_manual_time_ns(0);
  {
    EthercatOptions options;
    options.lockstep = true;
    EthercatRobot robot(std::make_unique<LoopbackLink>(*bus), StrideRobotBusConfig(), options);
    robot.BringUp();
    RobotState s;
    JointCommand pd = MakeDampingCommand(1, 0, 3.0);
    pd.mode.fill(DriveMode::kPdTorque);
    pd.kp.fill(50.0);
    robot.WriteCommand(pd);
    ASSERT_EQ(robot.ReadState(s, 0), HalStatus::kOk);
    ASSERT_EQ(bus->drive(4).applied().mode, DriveMode::kPdTorque);
    robot.WriteCommand(MakeDampingCommand(2, s.sequence, 3.0));
  }
  for (int n = 0; n < bus->drives(); ++n) {
    EXPECT_EQ(bus->drive(n).applied().mode, DriveMode::kDamping) << n;
    EXPECT_FLOAT_EQ(bus->drive(n).applied().kd, 3.0f) << n;
  }
}

TEST(EthercatRobot, DistributedClockStampsAreTheBusTime) {
  auto bus = emulator::EmulatedBus::MakeStrideRobot();
  bus->set_manual_time_ns(0);
  EthercatOptions options;
  options.lockstep = true;
  options.stamps = StampClock::kDistributedClock;
  EthercatRobot robot(std::make_unique<LoopbackLink>(*bus), StrideRobotBusConfig(), options);
  robot.BringUp();
  RobotState s;
  bus->set_manual_time_ns(7500000);
  ASSERT_EQ(robot.ReadState(s, 0), HalStatus::kOk);
  EXPECT_EQ(s.stamp_ns, 7500000);
  bus->set_manual_time_ns(10000000);
  ASSERT_EQ(robot.ReadState(s, 0), HalStatus::kOk);
  EXPECT_EQ(s.stamp_ns, 10000000);
  // a missed cycle keeps the stamp of the inputs it holds
  bus->set_manual_time_ns(12500000);
  bus->DropNextFrames(1);
  ASSERT_EQ(robot.ReadState(s, 0), HalStatus::kOk);
  EXPECT_EQ(s.drive_status[0], DriveStatus::kNoData);
  EXPECT_EQ(s.stamp_ns, 10000000);
}

// stride-sim's segment beside the bus: depth frames in, the end of the session
TEST(EthercatRobot, SimSideChannelBringsDepthFramesAndTheEndOfTheSession) {
  const std::string name = MakeShmName();
  auto server = ShmServer::Create(name, SyncMode::kLockstep);
  auto bus = emulator::EmulatedBus::MakeStrideRobot();
  bus->set_manual_time_ns(0);
  EthercatOptions options;
  options.lockstep = true;
  EthercatRobot robot(std::make_unique<LoopbackLink>(*bus), StrideRobotBusConfig(), options);
  std::vector<float> pixels(kMaxDepthPixels, 0.0f);
  DepthFrameHeader header;
  EXPECT_FALSE(robot.ReadDepthFrame(header, pixels.data())) << "no side channel: no depth";
  robot.AttachSimSideChannel(ShmClient::Open(name, 1.0));
  robot.BringUp();
  RobotState s;
  ASSERT_EQ(robot.ReadState(s, 0), HalStatus::kOk);
  EXPECT_FALSE(robot.ReadDepthFrame(header, pixels.data()));
  DepthFrameHeader sent;
  sent.sequence = 1;
  sent.stamp_ns = 2500000;
  sent.width = 4;
  sent.height = 2;
  const std::vector<float> image = {1, 2, 3, 4, 5, 6, 7, 8};
  server->PublishDepthFrame(sent, image.data());
  ASSERT_TRUE(robot.ReadDepthFrame(header, pixels.data()));
  EXPECT_EQ(header.sequence, 1u);
  EXPECT_EQ(header.width, 4);
  EXPECT_EQ(pixels[5], 6.0f);
  EXPECT_FALSE(robot.ReadDepthFrame(header, pixels.data())) << "the same frame twice";
  // the simulator ends the session: no further cycle goes out
  const std::uint64_t cycles = robot.ethercat_counters().bus.cycles;
  server->SignalShutdown();
  EXPECT_EQ(robot.ReadState(s, 0), HalStatus::kShutdown);
  EXPECT_EQ(robot.ethercat_counters().bus.cycles, cycles);
}

TEST(EthercatRobot, ReadStateAndWriteCommandDoNotAllocate) {
  if (!stride::testing::kMallocCounterAvailable) GTEST_SKIP() << "malloc counting is not available under ASan";
  Robot r;
  RobotState s;
  JointCommand c = MakeDampingCommand(1, 0, 3.0);
  r.robot->ReadState(s, 0);
  stride::testing::MallocCounter counter;
  for (int i = 0; i < 200; ++i) {
    r.robot->ReadState(s, 0);
    c.sequence = i;
    r.robot->WriteCommand(c);
  }
  r.bus->DropNextFrames(1);
  r.robot->ReadState(s, 0);
  r.bus->drive(1).InjectFault();
  for (int i = 0; i < 3; ++i) r.robot->ReadState(s, 0);
  r.robot->RequestFaultReset();
  for (int i = 0; i < 5; ++i) r.robot->ReadState(s, 0);
  EXPECT_EQ(counter.count(), 0u);
}

// the same with stride-sim's side channel and the distributed-clock stamps
TEST(EthercatRobot, WithTheSimSideChannelReadStateAndDepthDoNotAllocate) {
  if (!stride::testing::kMallocCounterAvailable) GTEST_SKIP() << "malloc counting is not available under ASan";
  const std::string name = MakeShmName();
  auto server = ShmServer::Create(name, SyncMode::kLockstep);
  auto bus = emulator::EmulatedBus::MakeStrideRobot();
  bus->set_manual_time_ns(0);
  EthercatOptions options;
  options.lockstep = true;
  options.stamps = StampClock::kDistributedClock;
  EthercatRobot robot(std::make_unique<LoopbackLink>(*bus), StrideRobotBusConfig(), options);
  robot.AttachSimSideChannel(ShmClient::Open(name, 1.0));
  robot.BringUp();
  std::vector<float> pixels(kMaxDepthPixels, 0.0f);
  const std::vector<float> image(16, 1.0f);
  DepthFrameHeader header;
  header.width = 4;
  header.height = 4;
  RobotState s;
  JointCommand c = MakeDampingCommand(1, 0, 3.0);
  stride::testing::MallocCounter counter;
  for (int i = 0; i < 200; ++i) {
    bus->set_manual_time_ns(2500000LL * i);
    robot.ReadState(s, 0);
    if (i % 10 == 0) {
      header.sequence = i / 10 + 1;
      server->PublishDepthFrame(header, image.data());
    }
    robot.ReadDepthFrame(header, pixels.data());
    robot.WriteCommand(c);
  }
  server->SignalShutdown();
  robot.ReadState(s, 0);
  EXPECT_EQ(counter.count(), 0u);
}

// the bus configuration file

TEST(BusConfig, TheRobotsFileLoads) {
  const BusConfig c = LoadBusConfig(std::string(STRIDE_SOURCE_DIR) + "/config/ethercat/anymal_bus.yaml");
  ASSERT_EQ(c.slaves.size(), 13u);
  EXPECT_EQ(c.slaves[0].vendor_id, kStrideVendorId);
  EXPECT_EQ(c.slaves[11].joint, 11);
  EXPECT_EQ(c.slaves[12].type, SlaveType::kImu);
  EXPECT_EQ(c.slaves[12].product_code, kImuProductCode);
  EXPECT_EQ(c.max_consecutive_misses, 3);
}

std::string Slaves(const std::string& first_drive) {
  std::string text = "slaves:\n" + first_drive;
  for (int j = 1; j < kNumJoints; ++j) {
    text += std::string("  - {name: ") + kJointNames[j] +
            ", type: drive, vendor_id: 0x1, product_code: 0x2, joint: " + kJointNames[j] +
            ", sign: 1, offset_rad: 0}\n";
  }
  return text + "  - {name: imu, type: imu, vendor_id: 0x1, product_code: 0x3}\n";
}

std::string ErrorOf(const std::string& yaml) {
  try {
    ParseBusConfig(yaml, "bus.yaml");
  } catch (const config::ConfigError& e) {
    return e.what();
  }
  return "";
}

TEST(BusConfig, ErrorsNameTheFileAndTheKey) {
  const std::string good =
      "  - {name: LF_HAA, type: drive, vendor_id: 0x1, product_code: 0x2, joint: LF_HAA, sign: -1, offset_rad: 0.2}\n";
  EXPECT_EQ(ErrorOf(Slaves(good)), "");
  EXPECT_EQ(ParseBusConfig(Slaves(good), "bus.yaml").slaves[0].sign, -1.0);
  const std::string typo = ErrorOf("watchdog_msec: 10\n" + Slaves(good));
  EXPECT_NE(typo.find("bus.yaml:1:1: unknown key 'watchdog_msec'"), std::string::npos) << typo;
  const std::string twice = ErrorOf(
      Slaves("  - {name: X, type: drive, vendor_id: 0x1, product_code: 0x2, joint: LF_HFE, sign: 1, offset_rad: 0}\n"));
  EXPECT_NE(twice.find("'slaves[1].joint': joint LF_HFE is already driven by slaves[0]"), std::string::npos) << twice;
  const std::string id = ErrorOf(Slaves(
      "  - {name: LF_HAA, type: drive, vendor_id: 0xZZ, product_code: 0x2, joint: LF_HAA, sign: 1, offset_rad: 0}\n"));
  EXPECT_NE(id.find("bus.yaml:2:"), std::string::npos) << id;
  EXPECT_NE(id.find("'slaves[0].vendor_id' = '0xZZ' must be a 32-bit number"), std::string::npos) << id;
  const std::string sign = ErrorOf(Slaves(
      "  - {name: LF_HAA, type: drive, vendor_id: 0x1, product_code: 0x2, joint: LF_HAA, sign: 0.5, offset_rad: 0}\n"));
  EXPECT_NE(sign.find("'slaves[0].sign' = 0.5"), std::string::npos) << sign;
  const std::string missing =
      ErrorOf(Slaves("  - {name: LF_HAA, type: drive, vendor_id: 0x1, product_code: 0x2, joint: LF_HAA, sign: 1}\n"));
  EXPECT_NE(missing.find("missing required key 'slaves[0].offset_rad'"), std::string::npos) << missing;
  const std::string joint = ErrorOf(Slaves(
      "  - {name: LF_HAA, type: drive, vendor_id: 0x1, product_code: 0x2, joint: LF_XXX, sign: 1, offset_rad: 0}\n"));
  EXPECT_NE(joint.find("'slaves[0].joint' = 'LF_XXX' is not a joint name"), std::string::npos) << joint;
  const std::string unmapped = ErrorOf(Slaves("  - {name: spare, type: imu, vendor_id: 0x1, product_code: 0x3}\n"));
  EXPECT_NE(unmapped.find("the bus has one IMU, this is the second"), std::string::npos) << unmapped;
}

}  // namespace
}  // namespace stride::hal::ethercat
