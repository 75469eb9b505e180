#include "hal/ethercat/master.h"

#include <cstdio>
#include <cstring>

#include "hal/shm_transport.h"

namespace stride::hal::ethercat {
namespace {

std::string Hex(std::uint32_t value, int digits) {
  char text[16];
  std::snprintf(text, sizeof text, "0x%0*X", digits, value);
  return text;
}

std::string AlStatusText(std::uint16_t status, std::uint16_t code) {
  std::string text = ToString(static_cast<AlState>(status & kAlStateMask));
  if ((status & kAlErrorFlag) != 0) text += " with the error flag";
  if (code != al_code::kNoError) text += ", AL status code " + Hex(code, 4) + " (" + AlStatusCodeText(code) + ")";
  return text;
}

constexpr std::size_t kAlStatusReadSize = 6;  // status(2) reserved(2) code(2)

}  // namespace

const char* ToString(CycleResult result) {
  switch (result) {
    case CycleResult::kOk: return "ok";
    case CycleResult::kLinkDown: return "link down";
    case CycleResult::kLinkError: return "link error";
    case CycleResult::kLost: return "frame lost";
    case CycleResult::kCorrupted: return "frame corrupted";
    case CycleResult::kWrongWkc: return "wrong working counter";
    case CycleResult::kSlaveNotOp: return "slave not in OP";
  }
  return "unknown";
}

Master::Master(FrameLink& link, std::vector<SlaveSpec> slaves, const MasterTiming& timing)
    : link_(link),
      slaves_(std::move(slaves)),
      timing_(timing),
      status_(slaves_.size()),
      frame_(kMaxFrameSize, 0),
      answer_(kMaxFrameSize, 0),
      status_offsets_(slaves_.size(), 0) {
  if (slaves_.empty()) throw BringUpError("the bus configuration names no slaves");
  for (std::size_t n = 0; n < slaves_.size(); ++n) {
    status_[n].station_address = static_cast<std::uint16_t>(kFirstStationAddress + n);
    status_[n].outputs_offset = outputs_size_;
    outputs_size_ += slaves_[n].outputs_size;
    if (slaves_[n].outputs_size > 0) expected_wkc_ = static_cast<std::uint16_t>(expected_wkc_ + 2);
    if (slaves_[n].inputs_size > 0) expected_wkc_ = static_cast<std::uint16_t>(expected_wkc_ + 1);
  }
  for (std::size_t n = 0; n < slaves_.size(); ++n) {
    status_[n].inputs_offset = outputs_size_ + inputs_size_;
    inputs_size_ += slaves_[n].inputs_size;
  }
  image_.assign(outputs_size_ + inputs_size_, 0);
  inputs_.assign(inputs_size_, 0);
  BuildCyclicFrame();
}

void Master::BuildCyclicFrame() {
  FrameBuilder builder(frame_.data(), frame_.size());
  builder.Begin(link_.mac());
  lrw_data_offset_ =
      builder.Add(Command::kLrw, 0, kImageLogicalStart, nullptr, static_cast<std::uint16_t>(image_.size()));
  for (std::size_t n = 0; n < slaves_.size(); ++n) {
    status_offsets_[n] = builder.Add(Command::kFprd, 0, PhysicalAddress(status_[n].station_address, reg::kAlStatus),
                                     nullptr, kAlStatusReadSize);
    if (status_offsets_[n] == FrameBuilder::kNoRoom) break;
  }
  system_time_offset_ =
      builder.Add(Command::kFprd, 0, PhysicalAddress(status_[0].station_address, reg::kDcSystemTime), nullptr, 8);
  if (image_.size() > kMaxDatagramData || lrw_data_offset_ == FrameBuilder::kNoRoom ||
      status_offsets_.back() == FrameBuilder::kNoRoom || system_time_offset_ == FrameBuilder::kNoRoom) {
    throw BringUpError("the process image (" + std::to_string(image_.size()) + " bytes) and the AL status reads of " +
                       std::to_string(slaves_.size()) + " slaves do not fit one EtherCAT frame");
  }
  frame_length_ = builder.Finish();
}

std::uint16_t Master::Transfer(Command command, std::uint32_t address, std::uint8_t* data, std::uint16_t length,
                               const std::string& what) {
  std::uint8_t frame[kMaxFrameSize];
  for (int attempt = 0; attempt <= timing_.frame_retries; ++attempt) {
    FrameBuilder builder(frame, sizeof frame);
    builder.Begin(link_.mac());
    const std::uint8_t index = NextIndex();
    builder.Add(command, index, address, data, length);
    const std::size_t frame_length = builder.Finish();
    std::size_t answer_length = 0;
    const LinkStatus status =
        link_.Transact(frame, frame_length, answer_.data(), answer_length, MonotonicNowNs() + timing_.frame_timeout_ns);
    if (status == LinkStatus::kTimeout) continue;
    if (status != LinkStatus::kOk) {
      throw BringUpError(
          what + ": " + ToString(status) +
          (link_.error_number() != 0 ? std::string(" (") + std::strerror(link_.error_number()) + ")" : ""));
    }
    if (ParseFrame(answer_.data(), answer_length, parsed_) != ParseStatus::kOk || parsed_.count != 1 ||
        parsed_.datagrams[0].command != command || parsed_.datagrams[0].length != length) {
      continue;  // a corrupted answer: try again
    }
    std::memcpy(data, answer_.data() + parsed_.datagrams[0].data_offset, length);
    return parsed_.datagrams[0].working_counter;
  }
  throw BringUpError(what + ": no answer within " + std::to_string(timing_.frame_timeout_ns / 1000) + " us (" +
                     std::to_string(timing_.frame_retries + 1) + " tries); is the bus connected?");
}

static std::string SlaveName(const std::vector<SlaveSpec>& slaves, int n) {
  return "slave " + std::to_string(n) + " '" + slaves[n].name + "' (station " +
         Hex(static_cast<std::uint32_t>(kFirstStationAddress + n), 4) + ")";
}

void Master::WriteRegister(int slave, std::uint16_t offset, const void* data, std::uint16_t length,
                           const std::string& what) {
  std::uint8_t buffer[64];
  std::memcpy(buffer, data, length);
  const std::uint16_t wkc = Transfer(Command::kFpwr, PhysicalAddress(status_[slave].station_address, offset), buffer,
                                     length, SlaveName(slaves_, slave) + ": " + what);
  if (wkc != 1) {
    throw BringUpError(SlaveName(slaves_, slave) + ": " + what + ": working counter " + std::to_string(wkc) +
                       ", expected 1 (the slave did not take the write)");
  }
}

void Master::ReadRegister(int slave, std::uint16_t offset, void* data, std::uint16_t length, const std::string& what) {
  std::uint8_t buffer[64] = {};
  const std::uint16_t wkc = Transfer(Command::kFprd, PhysicalAddress(status_[slave].station_address, offset), buffer,
                                     length, SlaveName(slaves_, slave) + ": " + what);
  if (wkc != 1) {
    throw BringUpError(SlaveName(slaves_, slave) + ": " + what + ": working counter " + std::to_string(wkc) +
                       ", expected 1 (the slave did not answer)");
  }
  std::memcpy(data, buffer, length);
}

int Master::CountSlaves() {
  std::uint8_t type[2] = {};
  return Transfer(Command::kBrd, PhysicalAddress(0, reg::kType), type, 2, "counting the slaves (BRD)");
}

void Master::AssignAddresses() {
  for (int n = 0; n < slave_count(); ++n) {
    std::uint8_t address[2];
    WriteU16(address, status_[n].station_address);
    const std::uint16_t wkc = Transfer(Command::kApwr, PhysicalAddress(AutoIncrementPosition(n), reg::kStationAddress),
                                       address, 2, "assigning station address to slave " + std::to_string(n));
    if (wkc != 1) {
      throw BringUpError("slave " + std::to_string(n) + ": station address write got working counter " +
                         std::to_string(wkc) + ", expected 1");
    }
  }
}

std::uint32_t Master::ReadSii(int slave, std::uint32_t word) {
  std::uint8_t request[6];
  WriteU16(request, kSiiReadCommand);
  WriteU32(request + 2, word);
  WriteRegister(slave, reg::kSiiControl, request, 6, "SII read request");
  const std::int64_t deadline = MonotonicNowNs() + timing_.state_timeout_ns;
  std::uint8_t control[2];
  do {
    ReadRegister(slave, reg::kSiiControl, control, 2, "SII status");
    if ((ReadU16(control) & (kSiiBusy | kSiiReadCommand)) == 0) break;
  } while (MonotonicNowNs() < deadline);
  if ((ReadU16(control) & (kSiiBusy | kSiiReadCommand)) != 0) {
    throw BringUpError(SlaveName(slaves_, slave) + ": SII EEPROM stays busy");
  }
  std::uint8_t data[4];
  ReadRegister(slave, reg::kSiiData, data, 4, "SII data");
  return ReadU32(data);
}

void Master::ReadIdentity(int slave) {
  SlaveStatus& s = status_[slave];
  s.vendor_id = ReadSii(slave, kSiiVendorId);
  s.product_code = ReadSii(slave, kSiiProductCode);
  s.revision = ReadSii(slave, kSiiRevision);
  s.serial = ReadSii(slave, kSiiSerial);
  std::uint8_t al[kAlStatusReadSize];
  ReadRegister(slave, reg::kAlStatus, al, kAlStatusReadSize, "AL status");
  s.al_status = ReadU16(al);
  s.al_status_code = ReadU16(al + 4);
}

std::vector<SlaveStatus> Master::Scan() {
  const int found = CountSlaves();
  if (found == 0) throw BringUpError("no EtherCAT slave answers on the bus");
  if (found != slave_count()) {
    throw BringUpError("found " + std::to_string(found) + " slaves on the bus, the bus configuration names " +
                       std::to_string(slave_count()));
  }
  AssignAddresses();
  for (int n = 0; n < slave_count(); ++n) ReadIdentity(n);
  return status_;
}

void Master::RequestState(int slave, AlState state) {
  const std::string target = ToString(state);
  std::uint8_t control[2];
  WriteU16(control, static_cast<std::uint16_t>(static_cast<std::uint16_t>(state) | kAlErrorFlag));
  WriteRegister(slave, reg::kAlControl, control, 2, std::string("requesting ") + target);
  const std::int64_t deadline = MonotonicNowNs() + timing_.state_timeout_ns;
  SlaveStatus& s = status_[slave];
  while (true) {
    std::uint8_t al[kAlStatusReadSize];
    ReadRegister(slave, reg::kAlStatus, al, kAlStatusReadSize, std::string("AL status while going to ") + target);
    s.al_status = ReadU16(al);
    s.al_status_code = ReadU16(al + 4);
    if ((s.al_status & kAlErrorFlag) != 0) {
      throw BringUpError(SlaveName(slaves_, slave) + " refused " + target + ": AL status " +
                         AlStatusText(s.al_status, s.al_status_code));
    }
    if ((s.al_status & kAlStateMask) == static_cast<std::uint16_t>(state)) return;
    if (MonotonicNowNs() > deadline) {
      throw BringUpError(SlaveName(slaves_, slave) + " did not reach " + target + " within " +
                         std::to_string(timing_.state_timeout_ns / 1000000) + " ms: AL status " +
                         AlStatusText(s.al_status, s.al_status_code));
    }
  }
}

void Master::RequestAll(AlState state) {
  for (int n = 0; n < slave_count(); ++n) RequestState(n, state);
}

void Master::BringUp() {
  Scan();
  RequestAll(AlState::kInit);
  for (int n = 0; n < slave_count(); ++n) {
    const SlaveStatus& s = status_[n];
    if (s.vendor_id != slaves_[n].vendor_id || s.product_code != slaves_[n].product_code) {
      throw BringUpError(SlaveName(slaves_, n) + " is vendor " + Hex(s.vendor_id, 8) + " product " +
                         Hex(s.product_code, 8) + ", the bus configuration expects vendor " +
                         Hex(slaves_[n].vendor_id, 8) + " product " + Hex(slaves_[n].product_code, 8));
    }
  }
  RequestAll(AlState::kPreOp);
  // the process image: FMMU 0 outputs (write), FMMU 1 inputs (read); one logical image
  for (int n = 0; n < slave_count(); ++n) {
    std::uint8_t fmmu[2 * kFmmuSize] = {};
    const SlaveStatus& s = status_[n];
    const auto fill = [&](std::uint8_t* f, std::uint32_t offset, std::uint16_t size, std::uint16_t physical,
                          std::uint8_t type) {
      if (size == 0) return;
      WriteU32(f, kImageLogicalStart + offset);
      WriteU16(f + 4, size);
      f[6] = 0;
      f[7] = 7;
      WriteU16(f + 8, physical);
      f[10] = 0;
      f[11] = type;
      f[12] = 1;
    };
    fill(fmmu, s.outputs_offset, slaves_[n].outputs_size, kOutputsPhysical, kFmmuTypeWrite);
    fill(fmmu + kFmmuSize, s.inputs_offset, slaves_[n].inputs_size, kInputsPhysical, kFmmuTypeRead);
    WriteRegister(n, reg::kFmmu0, fmmu, sizeof fmmu, "FMMU configuration");
    std::uint8_t watchdog[2];
    WriteU16(watchdog, static_cast<std::uint16_t>(timing_.watchdog_ms * 10));
    WriteRegister(n, reg::kWatchdogProcessData, watchdog, 2, "process-data watchdog");
  }
  RequestAll(AlState::kSafeOp);
  // valid (safe) outputs before OP, as ETG.1020 asks
  for (int i = 0; i < 3; ++i) Exchange();
  RequestAll(AlState::kOp);
  for (int i = 0; i < 10; ++i) {
    if (Exchange() == CycleResult::kOk) {
      // what bring-up saw (SAFE-OP cycles) is not a fault of the running bus
      counters_ = MasterCounters{};
      consecutive_misses_ = 0;
      return;
    }
  }
  throw BringUpError("the slaves reached OP but the cyclic exchange fails: " + std::string(ToString(Exchange())) +
                     " (working counter expected " + std::to_string(expected_wkc_) + ")");
}

CycleResult Master::Exchange() {
  ++counters_.cycles;
  const std::uint8_t index = NextIndex();
  // refresh the prebuilt frame: index, outputs, zeroed inputs and working counters
  std::uint8_t* frame = frame_.data();
  for (std::size_t at = kEthernetHeaderSize + kEthercatHeaderSize;;) {
    frame[at + 1] = index;
    const std::uint16_t len_field = ReadU16(frame + at + 6);
    const std::size_t length = len_field & kMaxDatagramData;
    std::memset(frame + at + kDatagramHeaderSize, 0, length);
    WriteU16(frame + at + kDatagramHeaderSize + length, 0);
    if ((len_field & kMoreDatagramsBit) == 0) break;
    at += kDatagramHeaderSize + length + kWorkingCounterSize;
  }
  std::memcpy(frame + lrw_data_offset_, image_.data(), outputs_size_);

  const std::uint64_t stale_before = link_.counters().stale_frames;
  std::size_t answer_length = 0;
  const LinkStatus status =
      link_.Transact(frame, frame_length_, answer_.data(), answer_length, MonotonicNowNs() + timing_.frame_timeout_ns);
  counters_.late_frames += link_.counters().stale_frames - stale_before;
  CycleResult result = CycleResult::kOk;
  if (status == LinkStatus::kLinkDown) {
    ++counters_.link_down;
    result = CycleResult::kLinkDown;
  } else if (status == LinkStatus::kError) {
    ++counters_.link_errors;
    result = CycleResult::kLinkError;
  } else if (status == LinkStatus::kTimeout) {
    ++counters_.lost_frames;
    result = CycleResult::kLost;
  } else if (ParseFrame(answer_.data(), answer_length, parsed_) != ParseStatus::kOk ||
             parsed_.count != slave_count() + 2 || parsed_.datagrams[0].command != Command::kLrw ||
             parsed_.datagrams[0].data_offset != lrw_data_offset_ || parsed_.datagrams[0].length != image_.size()) {
    ++counters_.corrupted_frames;
    result = CycleResult::kCorrupted;
  } else if (parsed_.datagrams[0].working_counter != expected_wkc_) {
    ++counters_.wkc_errors;
    result = CycleResult::kWrongWkc;
  } else {
    failed_slave_ = -1;
    for (int n = 0; n < slave_count(); ++n) {
      const DatagramView& d = parsed_.datagrams[n + 1];
      const std::uint8_t* al = answer_.data() + d.data_offset;
      SlaveStatus& s = status_[n];
      if (d.working_counter != 1 || d.command != Command::kFprd) {
        s.al_status = 0;
      } else {
        s.al_status = ReadU16(al);
        s.al_status_code = ReadU16(al + 4);
      }
      if (s.al_status != static_cast<std::uint16_t>(AlState::kOp) && failed_slave_ < 0) failed_slave_ = n;
    }
    if (failed_slave_ >= 0) {
      ++counters_.slave_state_errors;
      result = CycleResult::kSlaveNotOp;
    }
  }
  if (result == CycleResult::kOk) {
    std::memcpy(inputs_.data(), answer_.data() + lrw_data_offset_ + outputs_size_, inputs_size_);
    system_time_ns_ = static_cast<std::int64_t>(ReadU64(answer_.data() + system_time_offset_));
    ++counters_.fresh_cycles;
    consecutive_misses_ = 0;
  } else {
    ++consecutive_misses_;
  }
  return result;
}

}  // namespace stride::hal::ethercat
