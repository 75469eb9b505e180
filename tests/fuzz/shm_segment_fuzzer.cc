// libFuzzer target: the HAL's shared-memory transport read by a peer that writes every
// byte of the segment (hal/shm_transport.h, "Trust"). One real segment is created at
// start-up (ShmServer::Create); each input is copied over the peer-writable part of it,
// in this order, zero-filled where the input ends:
//   the layout up to the depth ring: magic, version, mode, flags, heartbeats, events, the
//   sequence-locked state and command, depth_frames_written
//   then the sequence lock and header of each depth slot (the pixels are not interpreted)
// and then the reading side of both ends runs on it as in a run: a client attaches
// (ShmClient::Open, whose checks the input may fail), waits for a state, reads the depth
// ring twice; the server reads the command and the client's heartbeat; an observer reads
// the state stamp. Contract: attach refusals are HalError; no read crashes, hangs or is
// undefined, whatever the bytes.
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <memory>
#include <string>
#include <vector>

#include <unistd.h>

#include "fuzz_support.h"
#include "hal/robot_types.h"
#include "hal/shm_transport.h"

namespace {

using namespace stride;

struct Segment {
  std::string name = "/stride-fuzz-" + std::to_string(getpid());  // tools/fuzz.sh removes it after a crash
  std::unique_ptr<hal::ShmServer> server = hal::ShmServer::Create(name, hal::SyncMode::kLockstep);
  hal::ShmLayout* layout = hal::MapShmForTest(name);
  std::vector<float> pixels = std::vector<float>(hal::kMaxDepthPixels);
};

Segment& TheSegment() {
  static Segment segment;
  return segment;
}

// copies the next `size` bytes of the input to `to` (zeros past its end)
void Overlay(void* to, std::size_t size, const std::uint8_t*& data, std::size_t& left) {
  const std::size_t n = std::min(size, left);
  std::memcpy(to, data, n);
  std::memset(static_cast<char*>(to) + n, 0, size - n);
  data += n;
  left -= n;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  Segment& s = TheSegment();
  Overlay(s.layout, offsetof(hal::ShmLayout, depth), data, size);
  for (hal::DepthSlot& slot : s.layout->depth) Overlay(&slot, offsetof(hal::DepthSlot, pixels), data, size);

  std::unique_ptr<hal::ShmClient> client;
  try {
    client = hal::ShmClient::Open(s.name, 0.0);
  } catch (const hal::HalError&) {
    return 0;
  }
  hal::RobotState state;
  if (client->WaitForState(20000, state) == hal::WaitResult::kReady) {
    if (state.sequence == 0) fuzz::Violation("a new state with sequence 0");
    (void)hal::IsFinite(state);
  }
  hal::DepthFrameHeader header;
  std::uint64_t dropped = 0;
  for (int i = 0; i < 2; ++i) {
    if (client->ReadLatestDepthFrame(header, s.pixels.data(), dropped) &&
        header.sequence != s.layout->depth_frames_written.load()) {
      fuzz::Violation("a depth frame read from another slot than the newest");
    }
  }
  (void)client->ServerHeartbeatAgeNs();

  hal::JointCommand command;
  if (s.server->LatestCommand(command)) (void)hal::HasKnownModes(command);
  if (s.server->WaitForCommand(20000, command) == hal::WaitResult::kReady) {
    (void)hal::HasKnownModes(command);
    (void)hal::IsFinite(command);
  }
  (void)s.server->ClientHeartbeatAgeNs();
  if (auto observer = hal::ShmObserver::TryOpen(s.name)) (void)observer->LatestStateStampNs();
  return 0;
}
