#include "hal/ethercat/emulator/emulated_esc.h"

#include <algorithm>
#include <cstring>

namespace stride::hal::ethercat::emulator {
namespace {

constexpr std::int64_t kWatchdogTickNs = 100000;  // 100 us per unit at the reset divider 2498
constexpr std::uint16_t kEscType = 0x0011;

bool Overlaps(std::uint32_t a, std::uint32_t a_len, std::uint32_t b, std::uint32_t b_len) {
  return a < b + b_len && b < a + a_len;
}

}  // namespace

EmulatedEsc::EmulatedEsc(const EscIdentity& identity, std::unique_ptr<SlaveDevice> device)
    : registers_(kRegisterSpace, 0), eeprom_(128, 0), device_(std::move(device)) {
  WriteU16(registers_.data() + reg::kType, kEscType);
  WriteU16(registers_.data() + reg::kWatchdogDivider, 2498);
  WriteU32(eeprom_.data() + 2 * kSiiVendorId, identity.vendor_id);
  WriteU32(eeprom_.data() + 2 * kSiiProductCode, identity.product_code);
  WriteU32(eeprom_.data() + 2 * kSiiRevision, identity.revision);
  WriteU32(eeprom_.data() + 2 * kSiiSerial, identity.serial);
  SetAlStatus(AlState::kInit, false, al_code::kNoError);
}

AlState EmulatedEsc::al_state() const { return static_cast<AlState>(registers_[reg::kAlStatus] & kAlStateMask); }
std::uint16_t EmulatedEsc::al_status() const { return ReadU16(registers_.data() + reg::kAlStatus); }
std::uint16_t EmulatedEsc::al_status_code() const { return ReadU16(registers_.data() + reg::kAlStatusCode); }
std::uint16_t EmulatedEsc::station_address() const { return ReadU16(registers_.data() + reg::kStationAddress); }

void EmulatedEsc::SetAlStatus(AlState state, bool error, std::uint16_t code) {
  WriteU16(registers_.data() + reg::kAlStatus,
           static_cast<std::uint16_t>(static_cast<std::uint16_t>(state) | (error ? kAlErrorFlag : 0)));
  WriteU16(registers_.data() + reg::kAlStatusCode, code);
}

void EmulatedEsc::ForceState(AlState to, std::uint16_t code) {
  pending_state_ = AlState::kNone;
  SetAlStatus(to, true, code);
}

void EmulatedEsc::RefuseState(AlState state, std::uint16_t code) {
  refused_state_ = state;
  refused_code_ = code;
}

std::int64_t EmulatedEsc::watchdog_ns() const {
  return static_cast<std::int64_t>(ReadU16(registers_.data() + reg::kWatchdogProcessData)) * kWatchdogTickNs;
}

void EmulatedEsc::ReadRegisters(std::uint16_t offset, std::uint8_t* data, std::uint16_t length, bool bitwise_or) const {
  for (std::uint32_t i = 0; i < length; ++i) {
    const std::uint32_t at = offset + i;
    const std::uint8_t value = at < registers_.size() ? registers_[at] : 0;
    data[i] = bitwise_or ? static_cast<std::uint8_t>(data[i] | value) : value;
  }
}

void EmulatedEsc::WriteRegisters(std::uint16_t offset, const std::uint8_t* data, std::uint16_t length,
                                 std::int64_t now_ns) {
  const std::uint32_t end = std::min<std::uint32_t>(offset + length, registers_.size());
  for (std::uint32_t at = offset; at < end; ++at) {
    // read-only: ESC information, AL status / status code, the DC system time
    if (at < 0x0010 || (at >= reg::kAlStatus && at < reg::kAlStatus + 6) ||
        (at >= reg::kDcSystemTime && at < reg::kDcSystemTime + 8)) {
      continue;
    }
    registers_[at] = data[at - offset];
  }
  if (Overlaps(offset, length, kOutputsAddress, device_->outputs_size())) last_output_write_ns_ = now_ns;
  if (offset <= reg::kAlControl && reg::kAlControl + 2 <= offset + length) {
    OnAlControl(ReadU16(registers_.data() + reg::kAlControl));
  }
  if (offset <= reg::kSiiControl && reg::kSiiControl + 2 <= offset + length) {
    OnSiiControl(ReadU16(registers_.data() + reg::kSiiControl));
  }
}

void EmulatedEsc::OnSiiControl(std::uint16_t value) {
  if ((value & kSiiReadCommand) == 0) return;
  const std::uint32_t word = ReadU32(registers_.data() + reg::kSiiAddress);
  for (std::uint32_t i = 0; i < 4; ++i) {
    const std::uint32_t at = 2 * word + i;
    registers_[reg::kSiiData + i] = at < eeprom_.size() ? eeprom_[at] : 0xFF;
  }
  // the read completes at once: command and busy bits clear
  WriteU16(registers_.data() + reg::kSiiControl, 0);
}

bool EmulatedEsc::FmmuCovers(std::uint8_t type, std::uint16_t physical, std::uint16_t length) const {
  if (length == 0) return true;
  for (int n = 0; n < 16; ++n) {
    const std::uint8_t* f = registers_.data() + reg::kFmmu0 + n * kFmmuSize;
    if (f[12] != 0 && f[11] == type && ReadU16(f + 8) == physical && ReadU16(f + 4) >= length) return true;
  }
  return false;
}

void EmulatedEsc::OnAlControl(std::uint16_t value) {
  const auto requested = static_cast<AlState>(value & kAlStateMask);
  const bool acknowledge = (value & kAlErrorFlag) != 0;
  const AlState current = al_state();
  const bool error = (al_status() & kAlErrorFlag) != 0;
  if (error && !acknowledge && requested != AlState::kInit) return;  // an error waits for its acknowledge
  if (requested == current) {
    SetAlStatus(current, false, al_code::kNoError);
    pending_state_ = AlState::kNone;
    return;
  }
  if (requested == refused_state_ && refused_state_ != AlState::kNone) {
    ++counters_.refused_state_changes;
    SetAlStatus(current, true, refused_code_);
    return;
  }
  bool allowed = false;
  switch (requested) {
    case AlState::kInit: allowed = true; break;
    case AlState::kPreOp: allowed = current != AlState::kBoot; break;
    case AlState::kSafeOp:
      allowed = current == AlState::kPreOp || current == AlState::kSafeOp || current == AlState::kOp;
      break;
    case AlState::kOp: allowed = current == AlState::kSafeOp; break;
    case AlState::kBoot:
    case AlState::kNone: break;
  }
  if (requested != AlState::kInit && requested != AlState::kPreOp && requested != AlState::kSafeOp &&
      requested != AlState::kOp) {
    ++counters_.refused_state_changes;
    SetAlStatus(current, true, al_code::kUnknownState);
    return;
  }
  if (!allowed) {
    ++counters_.refused_state_changes;
    SetAlStatus(current, true, al_code::kInvalidStateChange);
    return;
  }
  if (requested == AlState::kSafeOp && current == AlState::kPreOp) {
    if (!FmmuCovers(kFmmuTypeWrite, kOutputsAddress, device_->outputs_size())) {
      ++counters_.refused_state_changes;
      SetAlStatus(current, true, al_code::kInvalidOutputConfig);
      return;
    }
    if (!FmmuCovers(kFmmuTypeRead, kInputsAddress, device_->inputs_size())) {
      ++counters_.refused_state_changes;
      SetAlStatus(current, true, al_code::kInvalidInputConfig);
      return;
    }
  }
  pending_state_ = requested;
  pending_frames_ = transition_delay_frames_;
  if (pending_frames_ == 0) CompletePendingState(now_ns_);
}

void EmulatedEsc::CompletePendingState(std::int64_t now_ns) {
  if (pending_state_ == AlState::kOp) {
    last_output_write_ns_ = now_ns;
    watchdog_tripped_ = false;
  }
  SetAlStatus(pending_state_, false, al_code::kNoError);
  pending_state_ = AlState::kNone;
}

void EmulatedEsc::Logical(std::uint8_t* data, std::uint32_t address, std::uint16_t length, bool read, bool write,
                          bool& did_read, bool& did_write, std::int64_t now_ns) {
  const AlState state = al_state();
  if (state != AlState::kSafeOp && state != AlState::kOp) return;  // process data only from SAFE-OP
  for (int n = 0; n < 16; ++n) {
    const std::uint8_t* f = registers_.data() + reg::kFmmu0 + n * kFmmuSize;
    if ((f[12] & 1) == 0) continue;
    const std::uint32_t logical = ReadU32(f);
    const std::uint16_t size = ReadU16(f + 4);
    const std::uint16_t physical = ReadU16(f + 8);
    const std::uint8_t type = f[11];
    const std::uint32_t lo = std::max(logical, address);
    const std::uint32_t hi = std::min(logical + size, address + length);
    if (lo >= hi) continue;
    const std::uint32_t phys = physical + (lo - logical);
    if (phys + (hi - lo) > registers_.size()) continue;
    if (type == kFmmuTypeRead && read) {
      std::memcpy(data + (lo - address), registers_.data() + phys, hi - lo);
      did_read = true;
    } else if (type == kFmmuTypeWrite && write) {
      std::memcpy(registers_.data() + phys, data + (lo - address), hi - lo);
      if (phys == kOutputsAddress) last_output_write_ns_ = now_ns;
      did_write = true;
    }
  }
}

void EmulatedEsc::HandleDatagram(std::uint8_t* frame, const DatagramView& d, std::int64_t now_ns) {
  if (disconnected_) return;
  now_ns_ = now_ns;
  WriteU64(registers_.data() + reg::kDcSystemTime, static_cast<std::uint64_t>(now_ns));
  std::uint8_t* data = frame + d.data_offset;
  std::uint8_t* address = frame + d.header_offset + 2;
  bool addressed = false, physical = false, read = false, write = false;
  switch (d.command) {
    case Command::kAprd:
    case Command::kApwr:
    case Command::kAprw:
      addressed = ReadU16(address) == 0;
      WriteU16(address, static_cast<std::uint16_t>(ReadU16(address) + 1));
      physical = true;
      break;
    case Command::kFprd:
    case Command::kFpwr:
    case Command::kFprw:
      addressed = d.adp() == station_address();
      physical = true;
      break;
    case Command::kBrd:
    case Command::kBwr:
    case Command::kBrw:
      addressed = true;
      WriteU16(address, static_cast<std::uint16_t>(ReadU16(address) + 1));
      physical = true;
      break;
    case Command::kLrd:
    case Command::kLwr:
    case Command::kLrw: break;
    case Command::kNop: return;
  }
  const bool reads = d.command == Command::kAprd || d.command == Command::kAprw || d.command == Command::kFprd ||
                     d.command == Command::kFprw || d.command == Command::kBrd || d.command == Command::kBrw ||
                     d.command == Command::kLrd || d.command == Command::kLrw;
  const bool writes = d.command == Command::kApwr || d.command == Command::kAprw || d.command == Command::kFpwr ||
                      d.command == Command::kFprw || d.command == Command::kBwr || d.command == Command::kBrw ||
                      d.command == Command::kLwr || d.command == Command::kLrw;
  std::uint16_t increment = 0;
  if (physical) {
    if (!addressed) return;
    ++counters_.datagrams_addressed;
    const bool broadcast = d.command == Command::kBrd || d.command == Command::kBrw;
    if (reads && writes) {
      // read-write: the old register content goes back, the new one is written
      std::uint8_t old[kMaxDatagramData];
      ReadRegisters(d.ado(), old, d.length, false);
      WriteRegisters(d.ado(), data, d.length, now_ns);
      std::memcpy(data, old, d.length);
      increment = 3;
    } else if (reads) {
      ReadRegisters(d.ado(), data, d.length, broadcast);
      increment = 1;
    } else {
      WriteRegisters(d.ado(), data, d.length, now_ns);
      increment = 1;
    }
  } else {
    Logical(data, d.address, d.length, reads, writes, read, write, now_ns);
    if (read || write) ++counters_.datagrams_addressed;
    increment = static_cast<std::uint16_t>((read ? 1 : 0) + (write ? (d.command == Command::kLrw ? 2 : 1) : 0));
  }
  std::uint8_t* wkc = frame + d.wkc_offset;
  WriteU16(wkc, static_cast<std::uint16_t>(ReadU16(wkc) + increment));
}

void EmulatedEsc::Tick(std::int64_t now_ns) {
  if (pending_state_ != AlState::kNone) {
    if (pending_frames_ > 0) {
      --pending_frames_;
    } else {
      CompletePendingState(now_ns);
    }
  }
  if (al_state() == AlState::kOp && device_->outputs_size() > 0 && watchdog_ns() > 0 && !watchdog_tripped_ &&
      now_ns - last_output_write_ns_ > watchdog_ns()) {
    watchdog_tripped_ = true;
    ++counters_.watchdog_trips;
    SetAlStatus(AlState::kSafeOp, true, al_code::kSyncManagerWatchdog);
  }
  if (al_state() != AlState::kOp && al_state() != AlState::kSafeOp) watchdog_tripped_ = false;
  const bool valid = al_state() == AlState::kOp && !watchdog_tripped_;
  device_->Update(registers_.data() + kOutputsAddress, valid, watchdog_tripped_, now_ns);
}

void EmulatedEsc::RefreshReads(std::uint8_t* frame, const DatagramView& d, std::int64_t now_ns) {
  if (disconnected_) return;
  now_ns_ = now_ns;
  WriteU64(registers_.data() + reg::kDcSystemTime, static_cast<std::uint64_t>(now_ns));
  std::uint8_t* data = frame + d.data_offset;
  if (d.command == Command::kLrd || d.command == Command::kLrw) {
    bool did_read = false, did_write = false;
    Logical(data, d.address, d.length, true, false, did_read, did_write, now_ns);
  } else if (d.command == Command::kFprd && d.adp() == station_address()) {
    ReadRegisters(d.ado(), data, d.length, false);
  }
}

void EmulatedEsc::Sample(std::int64_t now_ns) {
  if (!disconnected_) device_->Sample(registers_.data() + kInputsAddress, now_ns);
}

}  // namespace stride::hal::ethercat::emulator
