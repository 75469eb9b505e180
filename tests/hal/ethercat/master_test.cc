// The master against the emulated ESC chain over the loopback link: bring-up,
// cyclic exchange and every bus fault of issue 13 item 5, each detected and counted.
#include "hal/ethercat/master.h"

#include <gtest/gtest.h>

#include "hal/ethercat/drive_pdo.h"
#include "hal/ethercat/emulator/emulated_bus.h"
#include "hal/ethercat/loopback_link.h"
#include "test_support/malloc_counter.h"

namespace stride::hal::ethercat {
namespace {

std::vector<SlaveSpec> StrideSpecs() {
  std::vector<SlaveSpec> specs;
  for (int j = 0; j < kNumJoints; ++j) {
    specs.push_back({kJointNames[j], kStrideVendorId, kDriveProductCode, kDriveOutputsSize, kDriveInputsSize});
  }
  specs.push_back({"imu", kStrideVendorId, kImuProductCode, 0, kImuInputsSize});
  return specs;
}

MasterTiming FastTiming() {
  MasterTiming t;
  t.state_timeout_ns = 50000000;
  return t;
}

struct Fixture {
  std::unique_ptr<emulator::EmulatedBus> bus = emulator::EmulatedBus::MakeStrideRobot();
  LoopbackLink link{*bus};
  Master master{link, StrideSpecs(), FastTiming()};
  Fixture() { bus->set_manual_time_ns(0); }
};

TEST(Master, BringsThirteenSlavesToOp) {
  Fixture f;
  EXPECT_EQ(f.master.CountSlaves(), 13);
  f.master.BringUp();
  for (int n = 0; n < 13; ++n) {
    EXPECT_EQ(f.bus->esc(n).al_state(), AlState::kOp) << n;
    EXPECT_EQ(f.bus->esc(n).station_address(), 0x1000 + n);
    EXPECT_EQ(f.master.status(n).serial, n < 12 ? 1000u + n : 2000u);
    EXPECT_EQ(ReadU16(f.bus->esc(n).registers() + reg::kWatchdogProcessData), 1000);  // 100 ms
  }
  // 12 drives with outputs and inputs (2 + 1 each), the IMU with inputs only (1)
  EXPECT_EQ(f.master.expected_working_counter(), 37);
  EXPECT_EQ(f.master.Exchange(), CycleResult::kOk);
  EXPECT_EQ(f.master.counters().fresh_cycles, 1u);
}

TEST(Master, EachCycleReadsTheReferenceClocksSystemTime) {
  Fixture f;
  f.master.BringUp();
  f.bus->set_manual_time_ns(123456789012);
  ASSERT_EQ(f.master.Exchange(), CycleResult::kOk);
  EXPECT_EQ(f.master.system_time_ns(), 123456789012);
  // a cycle without fresh inputs keeps the time of the last good one
  f.bus->set_manual_time_ns(223456789012);
  f.bus->DropNextFrames(1);
  EXPECT_EQ(f.master.Exchange(), CycleResult::kLost);
  EXPECT_EQ(f.master.system_time_ns(), 123456789012);
}

TEST(Master, OutputsReachTheDrivesAndInputsComeBackThroughTheImage) {
  Fixture f;
  f.master.BringUp();
  f.bus->drive(7).set_plant(0.25, 0.5);
  ImuReading reading;
  reading.gyro_imu = {0.1, -0.2, 0.3};
  f.bus->imu().set_reading(reading);
  DriveOutputs out;
  out.controlword = cia402::kCwShutdown;
  Encode(out, f.master.outputs(7));
  ASSERT_EQ(f.master.Exchange(), CycleResult::kOk);
  EXPECT_EQ(f.bus->drive(7).state(), cia402::State::kReadyToSwitchOn);
  ASSERT_EQ(f.master.Exchange(), CycleResult::kOk);  // inputs of the cycle after
  const DriveInputs in = DecodeDriveInputs(f.master.inputs(7));
  EXPECT_EQ(cia402::Decode(in.statusword), cia402::State::kReadyToSwitchOn);
  EXPECT_FLOAT_EQ(in.q, 0.25f);
  EXPECT_FLOAT_EQ(in.qd, 0.5f);
  EXPECT_FLOAT_EQ(DecodeImuInputs(f.master.inputs(12)).gyro_imu[1], -0.2f);
}

TEST(Master, WrongSlaveCountIsReported) {
  auto bus = emulator::EmulatedBus::MakeStrideRobot();
  LoopbackLink link(*bus);
  auto specs = StrideSpecs();
  specs.pop_back();
  Master master(link, specs, FastTiming());
  try {
    master.BringUp();
    FAIL() << "bring-up with a missing slave in the config succeeded";
  } catch (const BringUpError& e) {
    EXPECT_NE(std::string(e.what()).find("found 13 slaves on the bus, the bus configuration names 12"),
              std::string::npos)
        << e.what();
  }
}

TEST(Master, WrongIdentityNamesTheSlaveAndBothIdentities) {
  auto bus = emulator::EmulatedBus::MakeStrideRobot();
  LoopbackLink link(*bus);
  auto specs = StrideSpecs();
  specs[4].product_code = 0x1234;
  Master master(link, specs, FastTiming());
  try {
    master.BringUp();
    FAIL();
  } catch (const BringUpError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("slave 4 'RF_HFE' (station 0x1004)"), std::string::npos) << m;
    EXPECT_NE(m.find("product 0x0000D401"), std::string::npos) << m;
    EXPECT_NE(m.find("expects vendor 0x00000A1B product 0x00001234"), std::string::npos) << m;
  }
}

TEST(Master, RefusedStateChangeReportsTheAlStatusCode) {
  Fixture f;
  f.bus->esc(3).RefuseState(AlState::kSafeOp, 0x001D);
  try {
    f.master.BringUp();
    FAIL();
  } catch (const BringUpError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("slave 3 'RF_HAA' (station 0x1003) refused SAFE-OP"), std::string::npos) << m;
    EXPECT_NE(m.find("AL status code 0x001D (invalid output configuration)"), std::string::npos) << m;
  }
}

TEST(Master, SlowStateChangesArePolledAndASlaveThatNeverArrivesTimesOut) {
  Fixture f;
  for (int n = 0; n < 13; ++n) f.bus->esc(n).set_transition_delay_frames(5);
  f.master.BringUp();  // each change takes 5 frames: polled until reached
  EXPECT_EQ(f.bus->esc(12).al_state(), AlState::kOp);

  Fixture g;
  g.bus->esc(9).set_transition_delay_frames(1 << 30);
  try {
    g.master.BringUp();
    FAIL();
  } catch (const BringUpError& e) {
    EXPECT_NE(std::string(e.what()).find("slave 9 'RH_HAA' (station 0x1009) did not reach PRE-OP within 50 ms"),
              std::string::npos)
        << e.what();
  }
}

TEST(Master, NoSlavesAnsweringIsAClearError) {
  emulator::EmulatedBus empty;
  LoopbackLink link(empty);
  Master master(link, StrideSpecs(), FastTiming());
  EXPECT_THROW(master.BringUp(), BringUpError);
}

// faults of the running bus (issue 13 item 5)

TEST(MasterFaults, LostFrameIsCountedAndInputsStayStale) {
  Fixture f;
  f.master.BringUp();
  f.bus->drive(0).set_plant(1.0, 0.0);
  ASSERT_EQ(f.master.Exchange(), CycleResult::kOk);
  f.bus->drive(0).set_plant(2.0, 0.0);
  f.bus->DropNextFrames(2);
  EXPECT_EQ(f.master.Exchange(), CycleResult::kLost);
  EXPECT_EQ(f.master.Exchange(), CycleResult::kLost);
  EXPECT_EQ(f.master.counters().lost_frames, 2u);
  EXPECT_EQ(f.master.consecutive_misses(), 2);
  EXPECT_FLOAT_EQ(DecodeDriveInputs(f.master.inputs(0)).q, 1.0f);  // held
  EXPECT_EQ(f.master.Exchange(), CycleResult::kOk);
  EXPECT_EQ(f.master.consecutive_misses(), 0);
  EXPECT_FLOAT_EQ(DecodeDriveInputs(f.master.inputs(0)).q, 2.0f);
}

TEST(MasterFaults, LateFrameIsDroppedByIndexAndCounted) {
  Fixture f;
  f.master.BringUp();
  f.link.DelayNextAnswer();
  EXPECT_EQ(f.master.Exchange(), CycleResult::kLost);  // its answer comes after the next frame
  EXPECT_EQ(f.master.Exchange(), CycleResult::kOk);    // the late answer is skipped
  EXPECT_EQ(f.master.counters().late_frames, 1u);
  EXPECT_EQ(f.master.counters().lost_frames, 1u);
}

TEST(MasterFaults, WrongWorkingCounterInvalidatesTheCycle) {
  Fixture f;
  f.master.BringUp();
  f.bus->esc(5).set_disconnected(true);
  EXPECT_EQ(f.master.Exchange(), CycleResult::kWrongWkc);
  EXPECT_EQ(f.master.counters().wkc_errors, 1u);
  f.bus->esc(5).set_disconnected(false);
  EXPECT_EQ(f.master.Exchange(), CycleResult::kOk);
}

TEST(MasterFaults, SlaveLeavingOpIsNamedWithItsCode) {
  Fixture f;
  f.master.BringUp();
  f.bus->esc(11).ForceState(AlState::kSafeOp, al_code::kSyncManagerWatchdog);
  EXPECT_EQ(f.master.Exchange(), CycleResult::kSlaveNotOp);
  EXPECT_EQ(f.master.failed_slave(), 11);
  EXPECT_EQ(f.master.status(11).al_status, 0x0014);
  EXPECT_EQ(f.master.status(11).al_status_code, al_code::kSyncManagerWatchdog);
  EXPECT_EQ(f.master.counters().slave_state_errors, 1u);
}

TEST(MasterFaults, LinkDownIsCounted) {
  Fixture f;
  f.master.BringUp();
  f.link.set_link_down(true);
  EXPECT_EQ(f.master.Exchange(), CycleResult::kLinkDown);
  EXPECT_EQ(f.master.counters().link_down, 1u);
  f.link.set_link_down(false);
  EXPECT_EQ(f.master.Exchange(), CycleResult::kOk);
}

TEST(MasterFaults, CorruptedFrameIsCounted) {
  Fixture f;
  f.master.BringUp();
  f.bus->CorruptNextFrame();
  EXPECT_EQ(f.master.Exchange(), CycleResult::kCorrupted);
  EXPECT_EQ(f.master.counters().corrupted_frames, 1u);
  EXPECT_EQ(f.master.Exchange(), CycleResult::kOk);
}

TEST(MasterFaults, MasterFallingSilentTripsTheDrivesWatchdog) {
  Fixture f;
  f.master.BringUp();
  f.bus->set_manual_time_ns(10000000);
  ASSERT_EQ(f.master.Exchange(), CycleResult::kOk);
  f.bus->set_manual_time_ns(10000000 + 101000000);  // 101 ms without outputs
  f.bus->Tick();
  for (int n = 0; n < 12; ++n) {
    EXPECT_EQ(f.bus->drive(n).status(), DriveStatus::kWatchdogDamping) << n;
    EXPECT_EQ(f.bus->esc(n).counters().watchdog_trips, 1u);
  }
  EXPECT_EQ(f.bus->esc(12).counters().watchdog_trips, 0u);  // the IMU has no outputs to watch
  EXPECT_EQ(f.master.Exchange(), CycleResult::kSlaveNotOp);
  EXPECT_EQ(f.master.status(0).al_status_code, al_code::kSyncManagerWatchdog);
}

TEST(Master, CyclicExchangeDoesNotAllocate) {
  if (!stride::testing::kMallocCounterAvailable) GTEST_SKIP() << "malloc counting is not available under ASan";
  Fixture f;
  f.master.BringUp();
  f.master.Exchange();
  stride::testing::MallocCounter counter;
  for (int i = 0; i < 100; ++i) f.master.Exchange();
  f.bus->DropNextFrames(1);
  f.master.Exchange();
  f.bus->CorruptNextFrame();
  f.master.Exchange();
  EXPECT_EQ(counter.count(), 0u);
}

}  // namespace
}  // namespace stride::hal::ethercat
