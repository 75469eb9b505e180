// EtherCAT protocol constants (ETG.1000 parts 3, 4 and 6): EtherType, datagram
// commands, the ESC registers the master uses, AL states and status codes, and the
// CiA 402 controlword / statusword bits. Values only; no code that can fail.
#pragma once

#include <cstddef>
#include <cstdint>

namespace stride::hal::ethercat {

inline constexpr std::uint16_t kEtherType = 0x88A4;
inline constexpr std::size_t kEthernetHeaderSize = 14;  // dst(6) src(6) type(2)
inline constexpr std::size_t kEthercatHeaderSize = 2;   // length:11, reserved:1, type:4
inline constexpr std::size_t kDatagramHeaderSize = 10;  // cmd idx address(4) len(2) irq(2)
inline constexpr std::size_t kWorkingCounterSize = 2;
inline constexpr std::size_t kMinFrameSize = 60;          // Ethernet minimum without FCS
inline constexpr std::size_t kMaxFrameSize = 1514;        // Ethernet maximum without FCS
inline constexpr std::uint16_t kEthercatTypePdu = 1;      // EtherCAT header type: DLPDU
inline constexpr std::uint16_t kMaxDatagramData = 0x7FF;  // 11-bit length field
inline constexpr std::uint16_t kMoreDatagramsBit = 0x8000;
inline constexpr std::uint16_t kCirculatingBit = 0x4000;

// Datagram commands (ETG.1000.4 table "EtherCAT command types").
enum class Command : std::uint8_t {
  kNop = 0,
  kAprd = 1,  // auto-increment physical read
  kApwr = 2,  // auto-increment physical write
  kAprw = 3,
  kFprd = 4,  // configured-address physical read
  kFpwr = 5,  // configured-address physical write
  kFprw = 6,
  kBrd = 7,  // broadcast read (slaves OR their data in)
  kBwr = 8,  // broadcast write
  kBrw = 9,
  kLrd = 10,  // logical read
  kLwr = 11,  // logical write
  kLrw = 12,  // logical read-write
};
bool IsKnown(Command command);
const char* ToString(Command command);  // "APRD", ...

// ESC registers (ETG.1000.4 / ESC datasheets).
namespace reg {
inline constexpr std::uint16_t kType = 0x0000;
inline constexpr std::uint16_t kStationAddress = 0x0010;
inline constexpr std::uint16_t kAlControl = 0x0120;
inline constexpr std::uint16_t kAlStatus = 0x0130;
inline constexpr std::uint16_t kAlStatusCode = 0x0134;
inline constexpr std::uint16_t kWatchdogDivider = 0x0400;
inline constexpr std::uint16_t kWatchdogProcessData = 0x0420;  // units of the divider (100 us)
inline constexpr std::uint16_t kSiiControl = 0x0502;           // bit 8 read command, bit 15 busy
inline constexpr std::uint16_t kSiiAddress = 0x0504;           // word address, 32 bit
inline constexpr std::uint16_t kSiiData = 0x0508;              // 32 bits read
inline constexpr std::uint16_t kFmmu0 = 0x0600;                // 16 bytes per FMMU
inline constexpr std::uint16_t kSyncManager0 = 0x0800;         // 8 bytes per sync manager
inline constexpr std::uint16_t kDcSystemTime = 0x0910;         // distributed clock: system time, 64 bit ns
}  // namespace reg

inline constexpr std::uint16_t kSiiReadCommand = 0x0100;
inline constexpr std::uint16_t kSiiBusy = 0x8000;
// SII EEPROM word addresses of the identity (ETG.2010)
inline constexpr std::uint32_t kSiiVendorId = 0x0008;
inline constexpr std::uint32_t kSiiProductCode = 0x000A;
inline constexpr std::uint32_t kSiiRevision = 0x000C;
inline constexpr std::uint32_t kSiiSerial = 0x000E;

// FMMU entry (16 bytes at 0x0600 + 16 n)
inline constexpr std::size_t kFmmuSize = 16;
inline constexpr std::uint8_t kFmmuTypeRead = 1;   // master reads: slave memory -> datagram
inline constexpr std::uint8_t kFmmuTypeWrite = 2;  // master writes: datagram -> slave memory

// AL states (AL control 0x0120 / AL status 0x0130, low nibble) and the error flag.
enum class AlState : std::uint8_t { kNone = 0, kInit = 1, kPreOp = 2, kBoot = 3, kSafeOp = 4, kOp = 8 };
inline constexpr std::uint16_t kAlStateMask = 0x0F;
inline constexpr std::uint16_t kAlErrorFlag = 0x10;  // status: error; control: acknowledge
const char* ToString(AlState state);                 // "INIT", "PRE-OP", ...

// AL status codes (ETG.1000.6 table "AL status codes"), the ones used here.
namespace al_code {
inline constexpr std::uint16_t kNoError = 0x0000;
inline constexpr std::uint16_t kUnspecified = 0x0001;
inline constexpr std::uint16_t kInvalidStateChange = 0x0011;
inline constexpr std::uint16_t kUnknownState = 0x0012;
inline constexpr std::uint16_t kSyncManagerWatchdog = 0x001B;
inline constexpr std::uint16_t kInvalidOutputConfig = 0x001D;
inline constexpr std::uint16_t kInvalidInputConfig = 0x001E;
}  // namespace al_code
const char* AlStatusCodeText(std::uint16_t code);  // "sync manager watchdog", ...

// CiA 402 (IEC 61800-7-201) controlword commands and statusword bits.
namespace cia402 {
inline constexpr std::uint16_t kCwDisableVoltage = 0x0000;
inline constexpr std::uint16_t kCwShutdown = 0x0006;
inline constexpr std::uint16_t kCwSwitchOn = 0x0007;
inline constexpr std::uint16_t kCwEnableOperation = 0x000F;
inline constexpr std::uint16_t kCwFaultReset = 0x0080;  // acts on the rising edge

inline constexpr std::uint16_t kSwReadyToSwitchOn = 1u << 0;
inline constexpr std::uint16_t kSwSwitchedOn = 1u << 1;
inline constexpr std::uint16_t kSwOperationEnabled = 1u << 2;
inline constexpr std::uint16_t kSwFault = 1u << 3;
inline constexpr std::uint16_t kSwVoltageEnabled = 1u << 4;
inline constexpr std::uint16_t kSwQuickStop = 1u << 5;
inline constexpr std::uint16_t kSwSwitchOnDisabled = 1u << 6;

enum class State : std::uint8_t {
  kNotReadyToSwitchOn,
  kSwitchOnDisabled,
  kReadyToSwitchOn,
  kSwitchedOn,
  kOperationEnabled,
  kQuickStopActive,
  kFaultReactionActive,
  kFault,
};
// The drive state a statusword reports (the masks of IEC 61800-7-201 table 30).
State Decode(std::uint16_t statusword);
// The statusword a drive in `state` reports (bits 0-6; voltage enabled when powered).
std::uint16_t Encode(State state);
const char* ToString(State state);
}  // namespace cia402

}  // namespace stride::hal::ethercat
