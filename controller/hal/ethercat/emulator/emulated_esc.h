// An emulated EtherCAT slave controller (ESC): what a real ESC does with the datagrams
// that pass through it, plus the slave's AL state machine and its device behind the
// process data.
//
// - Register file (kRegisterSpace bytes): type 0x0000, station address 0x0010, AL
//   control 0x0120 / status 0x0130 / status code 0x0134, process-data watchdog 0x0420
//   (units of 100 us: the divider 0x0400 is fixed at its reset value 2498), SII
//   interface 0x0502-0x050B over a small EEPROM holding the identity at the ETG.2010
//   word addresses (vendor 0x08, product 0x0A, revision 0x0C, serial 0x0E), FMMUs at
//   0x0600 (16 bytes each, logical -> physical, type read/write, activate).
// - Simplification (documented): sync managers are not emulated. The device's
//   outputs live at physical address kOutputsAddress and its inputs at kInputsAddress;
//   the master maps them with two FMMUs. Mailbox / CoE is not emulated either.
// - Datagrams: auto-increment (APxx) addresses the slave whose position field is 0 and
//   every slave increments the field; FPxx matches the station address; BRD ORs the
//   register into the data, BWR writes; LRD/LWR/LRW go through the active FMMUs.
//   Working counter: +1 per read, +1 per write, +3 for a read-write (+1 read, +2
//   write) by each slave that took part (ETG.1000.4).
// - AL state machine: INIT -> PRE-OP -> SAFE-OP -> OP and back down; any other request
//   sets the error flag with code 0x0011; SAFE-OP needs the FMMUs of the device's
//   outputs / inputs (codes 0x001D / 0x001E). The error flag is cleared by a request
//   with the acknowledge bit (0x10).
// - Sync-manager watchdog: in OP, outputs not written for the watchdog time make the
//   device fall back to its safe state (a drive damps), the ESC go to SAFE-OP with the
//   error flag and code 0x001B, and the trip is counted.
// - Distributed clock: the system time 0x0910 (64 bit, ns) reads as the bus's clock at
//   the datagram (read-only here: the offset and delay compensation of a real DC are not
//   emulated, every slave of the bus has the same time).
// - Lock-step (emulated_bus.h): RefreshReads takes a datagram's reads again after the
//   plant advanced within the frame.
//
// Configuration allocates; HandleDatagram, RefreshReads and Tick do not allocate, lock
// or throw.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <vector>

#include "hal/ethercat/frame_codec.h"
#include "hal/ethercat/protocol.h"

namespace stride::hal::ethercat::emulator {

inline constexpr std::size_t kRegisterSpace = 0x2000;
inline constexpr std::uint16_t kOutputsAddress = 0x1000;
inline constexpr std::uint16_t kInputsAddress = 0x1800;

struct EscIdentity {
  std::uint32_t vendor_id = 0;
  std::uint32_t product_code = 0;
  std::uint32_t revision = 1;
  std::uint32_t serial = 0;
};

// The device behind the ESC (a drive, an IMU).
class SlaveDevice {
 public:
  virtual ~SlaveDevice() = default;
  virtual std::uint16_t outputs_size() const = 0;
  virtual std::uint16_t inputs_size() const = 0;
  // Called when a frame arrives, before its datagrams: the device samples its sensors
  // into `inputs` (so a frame carries the measurement of its own arrival time).
  virtual void Sample(std::uint8_t* inputs, std::int64_t now_ns) = 0;
  // Called once per processed frame after all datagrams (and by Tick without one):
  // `outputs` are the newest outputs; `outputs_valid` is true in OP with the watchdog
  // not tripped (a device applies outputs only then); `watchdog_tripped` says why they
  // are not. Both must not allocate.
  virtual void Update(const std::uint8_t* outputs, bool outputs_valid, bool watchdog_tripped, std::int64_t now_ns) = 0;
};

struct EscCounters {
  std::uint64_t datagrams_addressed = 0;
  std::uint64_t watchdog_trips = 0;
  std::uint64_t refused_state_changes = 0;
};

class EmulatedEsc {
 public:
  EmulatedEsc(const EscIdentity& identity, std::unique_ptr<SlaveDevice> device);

  // Processes one datagram of `frame` in place (the n-th slave in the chain sees it
  // after the n-1 before it). Ignored while the ESC is disconnected.
  void HandleDatagram(std::uint8_t* frame, const DatagramView& datagram, std::int64_t now_ns);
  // Before a frame's datagrams: the device samples its inputs.
  void Sample(std::int64_t now_ns);
  // The reads of a datagram this ESC already handled, taken again at `now_ns` (after
  // Sample): a logical read (LRD, the read part of LRW) copies the inputs again, an FPRD
  // addressed to this ESC its registers (the system time of `now_ns`). Working counters
  // and everything else stay as they are.
  void RefreshReads(std::uint8_t* frame, const DatagramView& datagram, std::int64_t now_ns);
  // After a frame: finishes pending state changes, runs the watchdog and the device.
  void Tick(std::int64_t now_ns);

  AlState al_state() const;
  std::uint16_t al_status() const;
  std::uint16_t al_status_code() const;
  std::uint16_t station_address() const;
  const EscCounters& counters() const { return counters_; }
  SlaveDevice& device() { return *device_; }
  const std::uint8_t* registers() const { return registers_.data(); }

  // fault knobs
  // The ESC leaves OP by itself: state `to` with the error flag and `code`.
  void ForceState(AlState to, std::uint16_t code);
  // A request for `state` is refused with the error flag and `code`.
  void RefuseState(AlState state, std::uint16_t code);
  // A requested state is reached `frames` frames later (0: at once).
  void set_transition_delay_frames(int frames) { transition_delay_frames_ = frames; }
  // A disconnected ESC forwards frames untouched (no data, no working counter).
  void set_disconnected(bool disconnected) { disconnected_ = disconnected; }

 private:
  void ReadRegisters(std::uint16_t offset, std::uint8_t* data, std::uint16_t length, bool bitwise_or) const;
  void WriteRegisters(std::uint16_t offset, const std::uint8_t* data, std::uint16_t length, std::int64_t now_ns);
  void Logical(std::uint8_t* data, std::uint32_t address, std::uint16_t length, bool read, bool write, bool& did_read,
               bool& did_write, std::int64_t now_ns);
  void OnAlControl(std::uint16_t value);
  void OnSiiControl(std::uint16_t value);
  void CompletePendingState(std::int64_t now_ns);
  void SetAlStatus(AlState state, bool error, std::uint16_t code);
  bool FmmuCovers(std::uint8_t type, std::uint16_t physical, std::uint16_t length) const;
  std::int64_t watchdog_ns() const;

  std::vector<std::uint8_t> registers_;
  std::vector<std::uint8_t> eeprom_;
  std::unique_ptr<SlaveDevice> device_;
  EscCounters counters_;
  AlState pending_state_ = AlState::kNone;
  int pending_frames_ = 0;
  int transition_delay_frames_ = 0;
  AlState refused_state_ = AlState::kNone;
  std::uint16_t refused_code_ = 0;
  bool disconnected_ = false;
  bool watchdog_tripped_ = false;
  std::int64_t last_output_write_ns_ = 0;
  std::int64_t now_ns_ = 0;  // time of the frame being processed
};

}  // namespace stride::hal::ethercat::emulator
