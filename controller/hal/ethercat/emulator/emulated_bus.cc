#include "hal/ethercat/emulator/emulated_bus.h"

#include <array>

#include "hal/ethercat/drive_pdo.h"
#include "hal/shm_transport.h"

namespace stride::hal::ethercat::emulator {

EmulatedBus::EmulatedBus() = default;

EmulatedDrive& EmulatedBus::AddDrive(const EscIdentity& identity, double kd_safe) {
  auto device = std::make_unique<EmulatedDrive>(kd_safe);
  EmulatedDrive* drive = device.get();
  escs_.push_back(std::make_unique<EmulatedEsc>(identity, std::move(device)));
  drives_.push_back(drive);
  return *drive;
}

EmulatedImu& EmulatedBus::AddImu(const EscIdentity& identity) {
  auto device = std::make_unique<EmulatedImu>();
  imu_ = device.get();
  escs_.push_back(std::make_unique<EmulatedEsc>(identity, std::move(device)));
  return *imu_;
}

std::unique_ptr<EmulatedBus> EmulatedBus::MakeStrideRobot(double kd_safe) {
  return MakeFromConfig(StrideRobotBusConfig(), kd_safe);
}

std::unique_ptr<EmulatedBus> EmulatedBus::MakeFromConfig(const BusConfig& config, double kd_safe) {
  auto bus = std::make_unique<EmulatedBus>();
  for (std::size_t n = 0; n < config.slaves.size(); ++n) {
    const BusSlaveConfig& s = config.slaves[n];
    if (s.type == SlaveType::kDrive) {
      bus->AddDrive({s.vendor_id, s.product_code, 1, static_cast<std::uint32_t>(1000 + n)}, kd_safe);
    } else {
      bus->AddImu({s.vendor_id, s.product_code, 1, 2000});
    }
  }
  return bus;
}

namespace {

bool IsCyclic(const ParsedFrame& parsed) {
  for (int i = 0; i < parsed.count; ++i) {
    if (parsed.datagrams[i].command == Command::kLrw) return true;
  }
  return false;
}

}  // namespace

std::int64_t EmulatedBus::now_ns() const { return manual_ ? manual_now_ns_ : MonotonicNowNs(); }

bool EmulatedBus::Process(std::uint8_t* frame, std::size_t length) {
  ++counters_.frames;
  if (drop_frames_ > 0) {
    --drop_frames_;
    ++counters_.frames_dropped;
    return false;
  }
  const std::int64_t now = now_ns();
  if (ParseFrame(frame, length, parsed_) != ParseStatus::kOk) {
    ++counters_.frames_unparsable;
    return true;
  }
  for (auto& esc : escs_) esc->Sample(now);
  for (int i = 0; i < parsed_.count; ++i) {
    for (auto& esc : escs_) esc->HandleDatagram(frame, parsed_.datagrams[i], now);
  }
  for (auto& esc : escs_) esc->Tick(now);
  const bool cyclic = IsCyclic(parsed_);
  if (cyclic) ++counters_.cyclic_frames;
  if (plant_ != nullptr && cyclic) {
    // lock-step: one control period of the plant, then the frame's reads once more
    plant_->AdvancePeriod(*this);
    ++counters_.lockstep_periods;
    const std::int64_t end = now_ns();
    for (auto& esc : escs_) esc->Sample(end);
    for (int i = 0; i < parsed_.count; ++i) {
      for (auto& esc : escs_) esc->RefreshReads(frame, parsed_.datagrams[i], end);
    }
  }
  // a real ESC sets the locally-administered bit of the source address on the way back
  frame[6] = static_cast<std::uint8_t>(frame[6] | 0x02);
  if (corrupt_next_ && parsed_.count > 0) {
    corrupt_next_ = false;
    ++counters_.frames_corrupted;
    WriteU16(frame + parsed_.datagrams[0].header_offset + 6, kMaxDatagramData);
  }
  return true;
}

void EmulatedBus::Tick() {
  const std::int64_t now = now_ns();
  for (auto& esc : escs_) esc->Tick(now);
}

bool ServeOnce(EmulatedBus& bus, FrameLink& link, std::int64_t deadline_ns) {
  std::array<std::uint8_t, kMaxFrameSize> frame;
  std::size_t length = 0;
  if (link.Receive(frame.data(), length, deadline_ns) != LinkStatus::kOk) return false;
  if (!bus.Process(frame.data(), length)) return true;
  return link.Send(frame.data(), length) == LinkStatus::kOk;
}

}  // namespace stride::hal::ethercat::emulator
