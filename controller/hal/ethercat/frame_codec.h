// Encoding and decoding of EtherCAT frames (ETG.1000.4 section 5): an Ethernet II
// header (broadcast destination, EtherType 0x88A4), the 2-byte EtherCAT header
// (bits 0-10 length of the datagrams in bytes, bit 11 reserved, bits 12-15 type = 1),
// then datagrams, each
//   cmd(1) index(1) address(4) len(2: bits 0-10 length, bit 14 circulating, bit 15
//   more datagrams follow) irq(2) data(len) working counter(2)
// all little-endian. Frames shorter than 60 bytes are zero-padded.
//
// Real-time safe: the builder writes into a caller's buffer and the parser fills a
// caller's array of views; nothing allocates, locks or throws.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>

#include "hal/ethercat/protocol.h"

namespace stride::hal::ethercat {

using MacAddress = std::array<std::uint8_t, 6>;
inline constexpr MacAddress kBroadcastMac{0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF};

// The 32-bit address field of a physical datagram: ADP (position or station address)
// in the low 16 bits, ADO (register offset) in the high 16 bits.
constexpr std::uint32_t PhysicalAddress(std::uint16_t adp, std::uint16_t ado) {
  return static_cast<std::uint32_t>(adp) | (static_cast<std::uint32_t>(ado) << 16);
}
// The ADP of the n-th slave (0-based) for auto-increment addressing: -n.
constexpr std::uint16_t AutoIncrementPosition(int n) { return static_cast<std::uint16_t>(-n); }

// little-endian helpers on raw bytes
inline std::uint16_t ReadU16(const std::uint8_t* p) { return static_cast<std::uint16_t>(p[0] | (p[1] << 8)); }
inline std::uint32_t ReadU32(const std::uint8_t* p) {
  return static_cast<std::uint32_t>(p[0]) | (static_cast<std::uint32_t>(p[1]) << 8) |
         (static_cast<std::uint32_t>(p[2]) << 16) | (static_cast<std::uint32_t>(p[3]) << 24);
}
inline void WriteU16(std::uint8_t* p, std::uint16_t v) {
  p[0] = static_cast<std::uint8_t>(v);
  p[1] = static_cast<std::uint8_t>(v >> 8);
}
inline void WriteU32(std::uint8_t* p, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) p[i] = static_cast<std::uint8_t>(v >> (8 * i));
}
inline std::uint64_t ReadU64(const std::uint8_t* p) {
  return static_cast<std::uint64_t>(ReadU32(p)) | (static_cast<std::uint64_t>(ReadU32(p + 4)) << 32);
}
inline void WriteU64(std::uint8_t* p, std::uint64_t v) {
  for (int i = 0; i < 8; ++i) p[i] = static_cast<std::uint8_t>(v >> (8 * i));
}
float ReadF32(const std::uint8_t* p);
void WriteF32(std::uint8_t* p, float v);

// Builds one frame into a caller's buffer (at least kMaxFrameSize bytes).
class FrameBuilder {
 public:
  static constexpr std::size_t kNoRoom = static_cast<std::size_t>(-1);

  FrameBuilder(std::uint8_t* buffer, std::size_t capacity) : buffer_(buffer), capacity_(capacity) {}

  // Starts a frame: Ethernet header to broadcast from `source`, EtherCAT header.
  void Begin(const MacAddress& source);
  // Appends a datagram with `length` data bytes copied from `data` (zeros when null)
  // and a zero working counter; sets the previous datagram's more bit. Returns the
  // offset of its data in the buffer, or kNoRoom when it does not fit (the frame is
  // unchanged then).
  std::size_t Add(Command command, std::uint8_t index, std::uint32_t address, const void* data, std::uint16_t length);
  // Writes the EtherCAT header's length, pads to 60 bytes; returns the frame length.
  std::size_t Finish();

  std::size_t size() const { return size_; }
  int datagrams() const { return datagrams_; }

 private:
  std::uint8_t* buffer_;
  std::size_t capacity_;
  std::size_t size_ = 0;
  std::size_t last_header_ = 0;  // offset of the newest datagram's header
  int datagrams_ = 0;
};

// One datagram of a parsed frame, as offsets into the frame so that a slave can
// change its data, address and working counter in place.
struct DatagramView {
  Command command = Command::kNop;
  std::uint8_t index = 0;
  std::uint32_t address = 0;
  std::uint16_t length = 0;
  bool more = false;
  std::uint16_t irq = 0;
  std::size_t header_offset = 0;  // of the cmd byte
  std::size_t data_offset = 0;
  std::size_t wkc_offset = 0;
  std::uint16_t working_counter = 0;

  std::uint16_t adp() const { return static_cast<std::uint16_t>(address); }
  std::uint16_t ado() const { return static_cast<std::uint16_t>(address >> 16); }
};

enum class ParseStatus {
  kOk,
  kTooShort,          // shorter than the Ethernet + EtherCAT headers
  kNotEthercat,       // EtherType is not 0x88A4
  kBadHeader,         // EtherCAT header type is not 1, or its length exceeds the frame
  kTruncated,         // a datagram runs past the header's length
  kLengthMismatch,    // the datagrams do not fill the header's length exactly
  kTooManyDatagrams,  // more datagrams than the caller's array holds
};
const char* ToString(ParseStatus status);

struct ParsedFrame {
  static constexpr int kMaxDatagrams = 32;
  std::array<DatagramView, kMaxDatagrams> datagrams{};
  int count = 0;
  MacAddress source{};
};

// Parses `frame` (`length` bytes, padding allowed after the datagrams).
ParseStatus ParseFrame(const std::uint8_t* frame, std::size_t length, ParsedFrame& out);

}  // namespace stride::hal::ethercat
