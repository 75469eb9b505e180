// The emulated ESC chain against the working-counter and addressing rules of
// ETG.1000.4: +1 per slave that read, +1 per slave that wrote, LRW +1 read / +2 write;
// auto-increment addresses the slave at position 0 and every slave increments ADP.
#include "hal/ethercat/emulator/emulated_bus.h"

#include <gtest/gtest.h>

#include <vector>

#include "hal/ethercat/loopback_link.h"
#include "hal/ethercat/master.h"

namespace stride::hal::ethercat::emulator {
namespace {

struct Answer {
  std::vector<std::uint8_t> data;
  std::uint16_t wkc = 0;
  std::uint16_t adp = 0;
};

Answer SendThrough(EmulatedBus& bus, Command command, std::uint32_t address, std::vector<std::uint8_t> data) {
  std::uint8_t frame[kMaxFrameSize];
  FrameBuilder b(frame, sizeof frame);
  b.Begin({2, 0, 0, 0, 0, 1});
  b.Add(command, 1, address, data.data(), static_cast<std::uint16_t>(data.size()));
  const std::size_t length = b.Finish();
  EXPECT_TRUE(bus.Process(frame, length));
  ParsedFrame parsed;
  EXPECT_EQ(ParseFrame(frame, length, parsed), ParseStatus::kOk);
  const DatagramView& d = parsed.datagrams[0];
  return {std::vector<std::uint8_t>(frame + d.data_offset, frame + d.data_offset + d.length), d.working_counter,
          d.adp()};
}

std::unique_ptr<EmulatedBus> ThreeDrives() {
  auto bus = std::make_unique<EmulatedBus>();
  for (std::uint32_t n = 0; n < 3; ++n) bus->AddDrive({0x11, 0x22, 1, n});
  bus->set_manual_time_ns(0);
  return bus;
}

TEST(EmulatedEsc, BroadcastReadCountsEverySlaveAndAdvancesAdp) {
  auto bus = ThreeDrives();
  const Answer a = SendThrough(*bus, Command::kBrd, PhysicalAddress(0, reg::kType), {0, 0});
  EXPECT_EQ(a.wkc, 3);
  EXPECT_EQ(a.adp, 3);
  EXPECT_EQ(a.data, (std::vector<std::uint8_t>{0x11, 0x00}));  // ESC type, ORed
}

TEST(EmulatedEsc, AutoIncrementAddressesOnlyThePositionZeroSlave) {
  auto bus = ThreeDrives();
  const Answer a =
      SendThrough(*bus, Command::kApwr, PhysicalAddress(AutoIncrementPosition(1), reg::kStationAddress), {0x34, 0x12});
  EXPECT_EQ(a.wkc, 1);
  EXPECT_EQ(a.adp, 2);  // -1 + 3 increments
  EXPECT_EQ(bus->esc(0).station_address(), 0);
  EXPECT_EQ(bus->esc(1).station_address(), 0x1234);
  EXPECT_EQ(bus->esc(2).station_address(), 0);
  const Answer read =
      SendThrough(*bus, Command::kAprd, PhysicalAddress(AutoIncrementPosition(1), reg::kStationAddress), {0, 0});
  EXPECT_EQ(read.wkc, 1);
  EXPECT_EQ(read.data, (std::vector<std::uint8_t>{0x34, 0x12}));
  const Answer fp = SendThrough(*bus, Command::kFprd, PhysicalAddress(0x1234, reg::kStationAddress), {0, 0});
  EXPECT_EQ(fp.wkc, 1);
  const Answer none = SendThrough(*bus, Command::kFprd, PhysicalAddress(0x4321, reg::kStationAddress), {0, 0});
  EXPECT_EQ(none.wkc, 0);
}

TEST(EmulatedEsc, BroadcastWriteCountsEveryWriter) {
  auto bus = ThreeDrives();
  const Answer a = SendThrough(*bus, Command::kBwr, PhysicalAddress(0, reg::kWatchdogProcessData), {0xE8, 0x03});
  EXPECT_EQ(a.wkc, 3);
  for (int n = 0; n < 3; ++n) EXPECT_EQ(ReadU16(bus->esc(n).registers() + reg::kWatchdogProcessData), 1000);
}

TEST(EmulatedEsc, AlStateMachineRefusesSkippedStatesWithCode0x0011) {
  auto bus = ThreeDrives();
  SendThrough(*bus, Command::kApwr, PhysicalAddress(0, reg::kStationAddress), {0x00, 0x10});
  SendThrough(*bus, Command::kFpwr, PhysicalAddress(0x1000, reg::kAlControl), {0x08, 0x00});  // INIT -> OP
  EXPECT_EQ(bus->esc(0).al_status(), 0x0011);  // INIT with the error flag
  EXPECT_EQ(bus->esc(0).al_status_code(), al_code::kInvalidStateChange);
  // without the acknowledge bit the error stays
  SendThrough(*bus, Command::kFpwr, PhysicalAddress(0x1000, reg::kAlControl), {0x02, 0x00});
  EXPECT_EQ(bus->esc(0).al_status(), 0x0011);
  SendThrough(*bus, Command::kFpwr, PhysicalAddress(0x1000, reg::kAlControl), {0x12, 0x00});
  EXPECT_EQ(bus->esc(0).al_status(), 0x0002);
  EXPECT_EQ(bus->esc(0).al_status_code(), 0);
  // SAFE-OP without the FMMUs of the process data: invalid output configuration
  SendThrough(*bus, Command::kFpwr, PhysicalAddress(0x1000, reg::kAlControl), {0x04, 0x00});
  EXPECT_EQ(bus->esc(0).al_status(), 0x0012);
  EXPECT_EQ(bus->esc(0).al_status_code(), al_code::kInvalidOutputConfig);
}

TEST(EmulatedEsc, SiiReadReturnsTheIdentityWords) {
  auto bus = ThreeDrives();
  SendThrough(*bus, Command::kApwr, PhysicalAddress(AutoIncrementPosition(2), reg::kStationAddress), {0x02, 0x10});
  // control 0x0100 (read), word address 0x000E (serial)
  SendThrough(*bus, Command::kFpwr, PhysicalAddress(0x1002, reg::kSiiControl), {0x00, 0x01, 0x0E, 0x00, 0x00, 0x00});
  const Answer data = SendThrough(*bus, Command::kFprd, PhysicalAddress(0x1002, reg::kSiiData), {0, 0, 0, 0});
  EXPECT_EQ(data.data, (std::vector<std::uint8_t>{0x02, 0x00, 0x00, 0x00}));
  SendThrough(*bus, Command::kFpwr, PhysicalAddress(0x1002, reg::kSiiControl), {0x00, 0x01, 0x08, 0x00, 0x00, 0x00});
  const Answer vendor = SendThrough(*bus, Command::kFprd, PhysicalAddress(0x1002, reg::kSiiData), {0, 0, 0, 0});
  EXPECT_EQ(vendor.data, (std::vector<std::uint8_t>{0x11, 0x00, 0x00, 0x00}));
}

// maps drive n's 24 output bytes at logical 40 n and 16 input bytes at 200 + 40 n
void MapAndGoToOp(EmulatedBus& bus) {
  for (int n = 0; n < bus.size(); ++n) {
    const auto station = static_cast<std::uint16_t>(0x1000 + n);
    SendThrough(bus, Command::kApwr, PhysicalAddress(AutoIncrementPosition(n), reg::kStationAddress),
                {static_cast<std::uint8_t>(station), static_cast<std::uint8_t>(station >> 8)});
    std::vector<std::uint8_t> fmmu(32, 0);
    WriteU32(fmmu.data(), 40 * n);
    WriteU16(fmmu.data() + 4, 24);
    WriteU16(fmmu.data() + 8, kOutputsAddress);
    fmmu[11] = kFmmuTypeWrite;
    fmmu[12] = 1;
    WriteU32(fmmu.data() + 16, 200 + 40 * n);
    WriteU16(fmmu.data() + 20, 16);
    WriteU16(fmmu.data() + 24, kInputsAddress);
    fmmu[27] = kFmmuTypeRead;
    fmmu[28] = 1;
    SendThrough(bus, Command::kFpwr, PhysicalAddress(station, reg::kFmmu0), fmmu);
    for (std::uint8_t state : {0x02, 0x04, 0x08})
      SendThrough(bus, Command::kFpwr, PhysicalAddress(station, reg::kAlControl), {state, 0});
    EXPECT_EQ(bus.esc(n).al_state(), AlState::kOp);
  }
}

TEST(EmulatedEsc, LogicalWorkingCountersFollowTheSpec) {
  auto bus = ThreeDrives();
  MapAndGoToOp(*bus);
  // LRW over outputs and inputs of all three: 3 x (1 read + 2 write)
  EXPECT_EQ(SendThrough(*bus, Command::kLrw, 0, std::vector<std::uint8_t>(320, 0)).wkc, 9);
  // LRW over the outputs only: 3 x 2
  EXPECT_EQ(SendThrough(*bus, Command::kLrw, 0, std::vector<std::uint8_t>(120, 0)).wkc, 6);
  // LRD over everything: 3 x 1 (reads only); LWR over everything: 3 x 1
  EXPECT_EQ(SendThrough(*bus, Command::kLrd, 0, std::vector<std::uint8_t>(320, 0)).wkc, 3);
  EXPECT_EQ(SendThrough(*bus, Command::kLwr, 0, std::vector<std::uint8_t>(320, 0)).wkc, 3);
  // LRW over the inputs of drive 1 only: 1
  EXPECT_EQ(SendThrough(*bus, Command::kLrw, 240, std::vector<std::uint8_t>(16, 0)).wkc, 1);
}

TEST(EmulatedEsc, OutputsReachTheDriveAndInputsComeBack) {
  auto bus = ThreeDrives();
  MapAndGoToOp(*bus);
  bus->drive(1).set_plant(0.5, -1.0);
  std::vector<std::uint8_t> image(320, 0);
  DriveOutputs out;
  out.controlword = cia402::kCwShutdown;
  out.mode = static_cast<std::uint8_t>(DriveMode::kPdTorque);
  out.q_des = 0.75f;
  out.kp = 10.0f;
  out.kd = 1.0f;
  out.tau_ff = 2.0f;
  for (std::uint16_t cw : {cia402::kCwShutdown, cia402::kCwSwitchOn, cia402::kCwEnableOperation}) {
    out.controlword = cw;
    Encode(out, image.data() + 40);
    SendThrough(*bus, Command::kLrw, 0, image);
  }
  EXPECT_EQ(bus->drive(1).state(), cia402::State::kOperationEnabled);
  const Answer a = SendThrough(*bus, Command::kLrw, 0, image);
  EXPECT_EQ(a.wkc, 9);
  const DriveInputs in = DecodeDriveInputs(a.data.data() + 240);
  EXPECT_EQ(cia402::Decode(in.statusword), cia402::State::kOperationEnabled);
  EXPECT_FLOAT_EQ(in.q, 0.5f);
  EXPECT_FLOAT_EQ(in.qd, -1.0f);
  // tau = tau_ff + kp (q* - q) + kd (qd* - qd) = 2 + 10 * 0.25 + 1 * 1
  EXPECT_FLOAT_EQ(in.tau, 5.5f);
  EXPECT_EQ(bus->drive(0).applied().mode, DriveMode::kDisabled);  // drive 0 was never enabled
}

TEST(EmulatedEsc, WatchdogDampsTheDriveAndLeavesOpWithCode0x001B) {
  auto bus = ThreeDrives();
  MapAndGoToOp(*bus);
  SendThrough(*bus, Command::kBwr, PhysicalAddress(0, reg::kWatchdogProcessData), {0xE8, 0x03});  // 1000 x 100 us
  bus->drive(2).set_plant(0.0, 2.0);
  bus->set_manual_time_ns(50000000);
  SendThrough(*bus, Command::kLrw, 0, std::vector<std::uint8_t>(320, 0));  // outputs refreshed at 50 ms
  bus->set_manual_time_ns(140000000);
  bus->Tick();
  EXPECT_EQ(bus->esc(2).al_state(), AlState::kOp);
  bus->set_manual_time_ns(160000000);
  bus->Tick();
  EXPECT_EQ(bus->esc(2).al_status(), 0x0014);  // SAFE-OP + error
  EXPECT_EQ(bus->esc(2).al_status_code(), al_code::kSyncManagerWatchdog);
  EXPECT_EQ(bus->esc(2).counters().watchdog_trips, 1u);
  EXPECT_EQ(bus->drive(2).status(), DriveStatus::kWatchdogDamping);
  EXPECT_EQ(bus->drive(2).applied().mode, DriveMode::kDamping);
  EXPECT_FLOAT_EQ(bus->drive(2).applied().tau, -2.0f * 2.0f);
}

TEST(EmulatedEsc, DistributedClockSystemTimeReadsAsTheBusClockAndIsReadOnly) {
  auto bus = ThreeDrives();
  SendThrough(*bus, Command::kApwr, PhysicalAddress(0, reg::kStationAddress), {0x00, 0x10});
  bus->set_manual_time_ns(0x0102030405060708);
  const Answer a =
      SendThrough(*bus, Command::kFprd, PhysicalAddress(0x1000, reg::kDcSystemTime), std::vector<std::uint8_t>(8, 0));
  EXPECT_EQ(a.wkc, 1);
  EXPECT_EQ(ReadU64(a.data.data()), 0x0102030405060708u);
  SendThrough(*bus, Command::kFpwr, PhysicalAddress(0x1000, reg::kDcSystemTime), std::vector<std::uint8_t>(8, 0xFF));
  bus->set_manual_time_ns(42);
  EXPECT_EQ(ReadU64(SendThrough(*bus, Command::kFprd, PhysicalAddress(0x1000, reg::kDcSystemTime),
                                std::vector<std::uint8_t>(8, 0))
                        .data.data()),
            42u);
}

// a plant that moves drive 1 and the clock by one period each time it is asked
class CountingPlant final : public LockstepPlant {
 public:
  void AdvancePeriod(EmulatedBus& bus) override {
    ++periods;
    applied_mode = bus.drive(1).applied().mode;
    applied_q_des = bus.drive(1).applied().q_des;
    bus.drive(1).set_measurement(0.1 * periods, -0.2 * periods, 3.0 * periods, DriveStatus::kTorqueLimited);
    bus.set_manual_time_ns(2500000 * periods);
  }
  int periods = 0;
  DriveMode applied_mode = DriveMode::kDisabled;
  float applied_q_des = 0;
};

// the frame of a cycle: LRW over the 3 drives' image, then an FPRD of drive 0's system time
struct CycleFrame {
  std::uint8_t bytes[kMaxFrameSize] = {};
  std::size_t length = 0;
  std::size_t lrw = 0, time = 0;
  explicit CycleFrame(const std::vector<std::uint8_t>& image) {
    FrameBuilder b(bytes, sizeof bytes);
    b.Begin({2, 0, 0, 0, 0, 1});
    lrw = b.Add(Command::kLrw, 1, 0, image.data(), static_cast<std::uint16_t>(image.size()));
    time = b.Add(Command::kFprd, 1, PhysicalAddress(0x1000, reg::kDcSystemTime), nullptr, 8);
    length = b.Finish();
  }
};

TEST(EmulatedBus, LockstepCycleTakesTheOutputsThenAdvancesThePlantThenReturnsItsNewState) {
  auto bus = ThreeDrives();
  MapAndGoToOp(*bus);
  CountingPlant plant;
  bus->set_lockstep_plant(&plant);
  // register frames (bring-up, --check-bus) do not move the plant
  SendThrough(*bus, Command::kFprd, PhysicalAddress(0x1000, reg::kAlStatus), {0, 0});
  EXPECT_EQ(plant.periods, 0);
  std::vector<std::uint8_t> image(320, 0);
  DriveOutputs out;
  out.mode = static_cast<std::uint8_t>(DriveMode::kPdTorque);
  out.q_des = 0.75f;
  for (std::uint16_t cw : {cia402::kCwShutdown, cia402::kCwSwitchOn, cia402::kCwEnableOperation}) {
    out.controlword = cw;
    Encode(out, image.data() + 40);
    CycleFrame frame(image);
    ASSERT_TRUE(bus->Process(frame.bytes, frame.length));
  }
  EXPECT_EQ(plant.periods, 3);
  EXPECT_EQ(plant.applied_mode, DriveMode::kPdTorque) << "the plant saw the command of the frame it advances";
  EXPECT_FLOAT_EQ(plant.applied_q_des, 0.75f);
  out.q_des = -0.5f;
  Encode(out, image.data() + 40);
  CycleFrame frame(image);
  ASSERT_TRUE(bus->Process(frame.bytes, frame.length));
  EXPECT_EQ(plant.periods, 4);
  EXPECT_FLOAT_EQ(plant.applied_q_des, -0.5f);
  EXPECT_EQ(bus->counters().lockstep_periods, 4u);
  ParsedFrame parsed;
  ASSERT_EQ(ParseFrame(frame.bytes, frame.length, parsed), ParseStatus::kOk);
  EXPECT_EQ(parsed.datagrams[0].working_counter, 9) << "the refreshed reads are not counted again";
  EXPECT_EQ(parsed.datagrams[1].working_counter, 1);
  // the inputs and the system time of the end of the period
  const DriveInputs in = DecodeDriveInputs(frame.bytes + frame.lrw + 240);
  EXPECT_FLOAT_EQ(in.q, 0.4f);
  EXPECT_FLOAT_EQ(in.qd, -0.8f);
  EXPECT_FLOAT_EQ(in.tau, 12.0f);
  EXPECT_EQ(in.drive_status, static_cast<std::uint8_t>(DriveStatus::kTorqueLimited));
  EXPECT_EQ(ReadU64(frame.bytes + frame.time), 4u * 2500000u);
  // the outputs in the frame are still the master's
  EXPECT_FLOAT_EQ(DecodeDriveOutputs(frame.bytes + frame.lrw + 40).q_des, -0.5f);
}

TEST(EmulatedBus, MadeFromABusConfigHasItsOrderAndIdentities) {
  BusConfig config = StrideRobotBusConfig();
  std::swap(config.slaves.front(), config.slaves.back());  // the IMU first
  config.slaves[0].product_code = 0x5555;
  auto bus = EmulatedBus::MakeFromConfig(config, 4.0);
  ASSERT_EQ(bus->size(), 13);
  EXPECT_EQ(bus->drives(), 12);
  EXPECT_EQ(bus->esc(0).device().inputs_size(), kImuInputsSize);
  EXPECT_EQ(bus->esc(0).device().outputs_size(), 0);
  EXPECT_EQ(bus->esc(1).device().outputs_size(), kDriveOutputsSize);
  LoopbackLink link(*bus);
  std::vector<SlaveSpec> specs = config.specs();
  Master master(link, specs, config.timing());
  const std::vector<SlaveStatus> found = master.Scan();
  EXPECT_EQ(found[0].product_code, 0x5555u);
  EXPECT_EQ(found[1].product_code, kDriveProductCode);
  EXPECT_EQ(found[1].serial, 1001u);
}

}  // namespace
}  // namespace stride::hal::ethercat::emulator
