// A small EtherCAT master for one segment of known slaves.
//
// Configure (constructor) and BringUp allocate and throw BringUpError with a message
// naming the slave, the step and, for a refused state change, the AL status code.
// Exchange (the cyclic process-data exchange) is real-time safe: it reuses one
// prebuilt frame, does not allocate, lock or throw, and reports through CycleResult
// and MasterCounters.
//
// Bring-up (ETG.1000 / ETG.1020 order):
//  1. BRD of the ESC type register: the working counter is the number of slaves;
//     it must equal the configured count.
//  2. APWR station address 0x1000 + n to the n-th slave (auto-increment position -n).
//  3. Every slave to INIT (error acknowledged), then its identity (vendor, product,
//     revision, serial) read from the SII EEPROM through 0x0502-0x050B and checked
//     against the configuration.
//  4. PRE-OP. (Mailbox / CoE PDO mapping is not used: the drives' PDOs are fixed, see
//     drive_pdo.h.) The process image is mapped with FMMU 0 (outputs, write) and
//     FMMU 1 (inputs, read) per slave onto the fixed physical process-data addresses
//     (kOutputsPhysical, kInputsPhysical); the process-data watchdog 0x0420 is set.
//  5. SAFE-OP, then a few cycles with valid (safe) outputs, then OP. Each state change
//     polls AL status 0x0130 until the state is reached, the error flag comes up (AL
//     status code 0x0134 read and reported) or the state timeout passes.
// Process image: the outputs of all slaves first (in slave order), then the inputs; the
// cyclic frame is one LRW over the whole image followed by an FPRD of AL status
// (0x0130, 6 bytes: status, reserved, code) per slave and an FPRD of the first slave's
// distributed-clock system time (0x0910, 8 bytes: the reference clock, system_time_ns).
//
// Cycle policy: a cycle's inputs are fresh only when the answer came in time, parsed,
// had the expected LRW working counter (2 per slave with outputs + 1 per slave with
// inputs) and every slave answered its AL status with OP and no error flag. Otherwise
// the inputs keep their last good values (stale) and the miss is counted by kind;
// consecutive_misses() counts misses since the last fresh cycle (the backend turns N
// of them into a HAL error).
#pragma once

#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#include "hal/ethercat/frame_link.h"
#include "hal/ethercat/protocol.h"

namespace stride::hal::ethercat {

class BringUpError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

inline constexpr std::uint16_t kFirstStationAddress = 0x1000;
inline constexpr std::uint16_t kOutputsPhysical = 0x1000;  // where a slave's outputs live
inline constexpr std::uint16_t kInputsPhysical = 0x1800;   // where a slave's inputs live
inline constexpr std::uint32_t kImageLogicalStart = 0x00010000;

struct SlaveSpec {
  std::string name;
  std::uint32_t vendor_id = 0;
  std::uint32_t product_code = 0;
  std::uint16_t outputs_size = 0;  // bytes, master -> slave
  std::uint16_t inputs_size = 0;   // bytes, slave -> master
};

struct MasterTiming {
  std::int64_t frame_timeout_ns = 2000000;     // answer to a frame (cyclic and bring-up)
  std::int64_t state_timeout_ns = 2000000000;  // one AL state change
  std::uint16_t watchdog_ms = 100;             // slaves' process-data watchdog (0: off)
  int frame_retries = 3;                       // bring-up frames are retried this often
};

struct SlaveStatus {
  std::uint16_t station_address = 0;
  std::uint32_t vendor_id = 0, product_code = 0, revision = 0, serial = 0;
  std::uint16_t al_status = 0;       // 0x0130 as last read
  std::uint16_t al_status_code = 0;  // 0x0134 as last read
  std::uint32_t outputs_offset = 0;  // byte offset in the image
  std::uint32_t inputs_offset = 0;
};

enum class CycleResult {
  kOk,
  kLinkDown,    // the interface is down
  kLinkError,   // another socket error
  kLost,        // no answer before the deadline (lost or late)
  kCorrupted,   // the answer does not parse or is not the frame that was sent
  kWrongWkc,    // LRW working counter not the expected one
  kSlaveNotOp,  // a slave did not answer its AL status with OP (or set the error flag)
};
const char* ToString(CycleResult result);

struct MasterCounters {
  std::uint64_t cycles = 0;
  std::uint64_t fresh_cycles = 0;
  std::uint64_t lost_frames = 0;
  std::uint64_t late_frames = 0;  // answers to earlier frames seen while waiting
  std::uint64_t corrupted_frames = 0;
  std::uint64_t wkc_errors = 0;
  std::uint64_t slave_state_errors = 0;
  std::uint64_t link_down = 0;
  std::uint64_t link_errors = 0;
};

class Master {
 public:
  // `link` must outlive the master.
  Master(FrameLink& link, std::vector<SlaveSpec> slaves, const MasterTiming& timing);

  // The number of slaves that answer a BRD (throws BringUpError when nothing answers).
  int CountSlaves();
  // Addresses, identities and AL states of the slaves, without changing their state
  // beyond the station addresses (for --check-bus). Throws BringUpError.
  std::vector<SlaveStatus> Scan();
  // The whole bring-up to OP (see the file comment). Throws BringUpError.
  void BringUp();

  // One cyclic exchange: sends the output image, waits for the answer until the frame
  // timeout, updates the input image when the cycle is good. Real-time safe.
  CycleResult Exchange();

  // the process image of slave n (sizes of its SlaveSpec)
  std::uint8_t* outputs(int slave) { return image_.data() + status_[slave].outputs_offset; }
  const std::uint8_t* inputs(int slave) const {
    return inputs_.data() + (status_[slave].inputs_offset - outputs_size_);
  }

  int slave_count() const { return static_cast<int>(slaves_.size()); }
  const SlaveSpec& spec(int slave) const { return slaves_[slave]; }
  const SlaveStatus& status(int slave) const { return status_[slave]; }
  const MasterCounters& counters() const { return counters_; }
  int consecutive_misses() const { return consecutive_misses_; }
  // [ns] the reference clock's (the first slave's) DC system time as the newest fresh
  // cycle read it (0 before one)
  std::int64_t system_time_ns() const { return system_time_ns_; }
  std::uint16_t expected_working_counter() const { return expected_wkc_; }
  // the slave whose AL state failed the newest check (-1: none)
  int failed_slave() const { return failed_slave_; }
  FrameLink& link() { return link_; }

 private:
  // one datagram exchanged with retries; returns the working counter and copies the
  // answer's data into `data`; throws BringUpError naming `what` when no answer comes
  std::uint16_t Transfer(Command command, std::uint32_t address, std::uint8_t* data, std::uint16_t length,
                         const std::string& what);
  void WriteRegister(int slave, std::uint16_t offset, const void* data, std::uint16_t length, const std::string& what);
  void ReadRegister(int slave, std::uint16_t offset, void* data, std::uint16_t length, const std::string& what);
  void AssignAddresses();
  void ReadIdentity(int slave);
  std::uint32_t ReadSii(int slave, std::uint32_t word);
  void RequestState(int slave, AlState state);
  void RequestAll(AlState state);
  void BuildCyclicFrame();
  std::uint8_t NextIndex() { return ++index_; }

  FrameLink& link_;
  std::vector<SlaveSpec> slaves_;
  MasterTiming timing_;
  std::vector<SlaveStatus> status_;
  std::uint32_t outputs_size_ = 0, inputs_size_ = 0;
  std::vector<std::uint8_t> image_;   // outputs then room for inputs (what the LRW carries)
  std::vector<std::uint8_t> inputs_;  // last good inputs
  std::vector<std::uint8_t> frame_;   // the prebuilt cyclic frame
  std::vector<std::uint8_t> answer_;
  std::size_t frame_length_ = 0;
  std::size_t lrw_data_offset_ = 0;
  std::vector<std::size_t> status_offsets_;  // data offsets of the AL status FPRDs
  std::size_t system_time_offset_ = 0;       // data offset of the DC system time FPRD
  std::int64_t system_time_ns_ = 0;
  std::uint16_t expected_wkc_ = 0;
  std::uint8_t index_ = 0;
  int consecutive_misses_ = 0;
  int failed_slave_ = -1;
  MasterCounters counters_;
  ParsedFrame parsed_;
};

}  // namespace stride::hal::ethercat
