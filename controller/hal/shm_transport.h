// Shared-memory transport between stride-sim (server) and the controller's `sim`
// HAL backend (client).
//
// Layout: one POSIX shared-memory object per run, created by the server. The
// header carries a magic number and a layout version: a client built against
// another layout refuses to attach with a message naming both versions. State and
// command are each a sequence-locked buffer (odd sequence = being written), and two
// event counters (shm_event.h: a futex each) signal "new state" and "new command".
// Heartbeats are CLOCK_MONOTONIC nanoseconds written by each side every cycle.
//
// Lock-step: server publishes state -> client reads it, answers with a command ->
// server waits for that command, steps one control period, publishes the next
// state. Real time: the server paces itself by the wall clock and uses the latest
// command; the client waits for each new state.
//
// Trust: the peer can write every byte of the segment, so nothing read from it is
// trusted further than it is checked. The name is unpredictable (MakeShmName) and the
// server creates the object exclusively with mode 0600; both sides refuse an object
// that another user owns or that group / others may open. Each writer keeps its
// seqlock sequence privately (a peer that flips a bit of the shared one cannot block
// the link for good), each waiter keeps the event count it saw privately, the layout
// fields are checked once at attach, and the HAL backend / the simulator validate what
// they read (finite numbers, drive modes). Errors of the wait are returned (kError with
// errno), never an abort.
//
// Waiting spins for up to 50 us before it blocks (lower hand-over latency in lock-step).
// Real-time safety: Publish*/Read*/Wait*/Send* do not allocate, lock or throw.
// Create/Open allocate and throw HalError.
#pragma once

#include <atomic>
#include <cstdint>
#include <memory>
#include <stdexcept>
#include <string>

#include "hal/robot_types.h"
#include "hal/shm_event.h"

namespace stride::hal {

class HalError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

inline constexpr std::uint64_t kShmMagic = 0x31304544495254'53ULL;  // "STRIDE01" little endian
inline constexpr std::uint32_t kShmLayoutVersion = 3;               // 2: depth frame ring; 3: futex events

enum class SyncMode : std::uint32_t { kLockstep = 0, kRealtime = 1 };
const char* ToString(SyncMode mode);
SyncMode ParseSyncMode(const std::string& text);  // "lockstep" | "realtime"; throws HalError

std::int64_t MonotonicNowNs();

// A single-writer sequence-locked value.
template <typename T>
struct SeqLocked {
  std::atomic<std::uint64_t> sequence{0};
  T value{};

  // `writer_sequence` is the writer's private copy of the sequence (starts at 0): the
  // shared one is only ever stored, never read back, by the writer.
  void Write(const T& v, std::uint64_t& writer_sequence);
  // Copies a consistent value; false when the writer kept it busy (retry later) or the
  // sequence is odd (being written, or scribbled on).
  bool Read(T& out) const;
};

// One depth frame slot of the ring: a sequence lock around header + pixels.
struct DepthSlot {
  std::atomic<std::uint64_t> lock{0};  // odd while being written
  DepthFrameHeader header;
  float pixels[kMaxDepthPixels];
};
inline constexpr int kDepthSlots = 3;

struct ShmLayout {
  std::uint64_t magic = 0;  // written last by the server, after everything else
  std::uint32_t version = 0;
  std::uint32_t layout_bytes = 0;
  std::uint32_t mode = 0;
  std::atomic<std::uint32_t> shutdown{0};
  std::atomic<std::uint32_t> client_attached{0};
  std::atomic<std::int64_t> server_heartbeat_ns{0};
  std::atomic<std::int64_t> client_heartbeat_ns{0};
  ShmEvent state_ready;    // bumped by the server after each state (and at shutdown)
  ShmEvent command_ready;  // bumped by the client after each command
  SeqLocked<RobotState> state;
  SeqLocked<JointCommand> command;
  std::atomic<std::uint64_t> depth_frames_written{0};  // frame k lives in slot (k-1) % kDepthSlots
  DepthSlot depth[kDepthSlots];
};

static_assert(std::atomic<std::uint64_t>::is_always_lock_free);
static_assert(std::atomic<std::int64_t>::is_always_lock_free);

enum class WaitResult { kReady, kTimeout, kShutdown, kError };

// A fresh segment name, "/stride-<pid>-<n>-<16 hex digits from getrandom(2)>": nobody can
// plant an object under it beforehand. Throws HalError when the kernel gives no
// randomness.
std::string MakeShmName();
// A POSIX shared-memory name as stride uses it: '/' and then 1 to 200 characters of
// [A-Za-z0-9._-]. Throws HalError naming what is wrong.
void CheckShmName(const std::string& name);

// Errors of the signalling, counted by each side (the waits also return kError).
struct ShmErrors {
  std::uint64_t wait_errors = 0;  // futex waits that failed (not a timeout)
  std::uint64_t post_errors = 0;  // futex wakes that failed
  int last_errno = 0;             // errno of the newest failure
};

// The simulator's side. Owns (creates and unlinks) the shared-memory object.
class ShmServer {
 public:
  // `name` is a POSIX shm name (MakeShmName). The object is created exclusively
  // (O_EXCL) with mode 0600 and checked to be this user's alone. Throws HalError if
  // it exists or the check fails.
  static std::unique_ptr<ShmServer> Create(const std::string& name, SyncMode mode);
  ~ShmServer();  // signals shutdown, unmaps, unlinks

  void PublishState(const RobotState& state);
  // Writes a depth frame into the next ring slot (never blocks; a slow reader loses
  // the oldest frames). `pixels` has header.width * header.height values.
  void PublishDepthFrame(const DepthFrameHeader& header, const float* pixels);
  // Lock-step: waits up to `timeout_ns` for the client's next command; kError when the
  // wait failed (errors().last_errno says why).
  WaitResult WaitForCommand(std::int64_t timeout_ns, JointCommand& out);
  // Real time: the newest command, if any has ever arrived. Never blocks.
  bool LatestCommand(JointCommand& out);
  void Heartbeat();
  bool client_attached() const;
  // Wall time since the client's last heartbeat (INT64_MAX before it attached, or when
  // the stamp in the segment is so far in the past that the age would overflow).
  std::int64_t ClientHeartbeatAgeNs() const;
  void SignalShutdown();
  const std::string& name() const { return name_; }
  const ShmErrors& errors() const { return errors_; }

 private:
  ShmServer(std::string name, ShmLayout* layout) : name_(std::move(name)), layout_(layout) {}
  void Post(ShmEvent& event);
  std::string name_;
  ShmLayout* layout_;
  // the writer's and waiter's own copies (never read back from the segment)
  std::uint64_t state_sequence_ = 0;
  std::uint32_t command_seen_ = 0;
  std::uint64_t depth_frames_written_ = 0;
  std::uint64_t depth_slot_sequence_[kDepthSlots] = {};
  ShmErrors errors_;
};

// The controller's side.
class ShmClient {
 public:
  // Waits up to `connect_timeout_s` for the server to create and initialise `name`.
  // Throws HalError naming the problem: not found, owned by another user or open to
  // group / others, bad magic, layout version mismatch, unknown sync mode.
  static std::unique_ptr<ShmClient> Open(const std::string& name, double connect_timeout_s);
  ~ShmClient();

  // Waits for a state newer than the last one read (older notifications count as one).
  // kShutdown once the server set the shutdown flag; kError when the wait failed
  // (errors().last_errno says why).
  WaitResult WaitForState(std::int64_t timeout_ns, RobotState& out);
  void SendCommand(const JointCommand& command);
  // Copies the newest depth frame if it is newer than the last one read; never blocks.
  // `pixels` must hold kMaxDepthPixels. Frames overwritten before they were read are
  // added to `dropped`. Returns false when there is no new (consistent) frame.
  bool ReadLatestDepthFrame(DepthFrameHeader& header, float* pixels, std::uint64_t& dropped);
  void Heartbeat();
  std::int64_t ServerHeartbeatAgeNs() const;  // as ShmServer::ClientHeartbeatAgeNs
  // True once the server ended the session (its shutdown flag). Never blocks.
  bool shutdown_signalled() const;
  SyncMode mode() const { return mode_; }  // read and checked once, at attach
  const ShmErrors& errors() const { return errors_; }

 private:
  ShmClient(std::string name, ShmLayout* layout, SyncMode mode)
      : name_(std::move(name)), layout_(layout), mode_(mode) {}
  std::string name_;
  ShmLayout* layout_;
  SyncMode mode_;
  std::uint64_t last_state_sequence_ = 0;
  std::uint64_t last_depth_frame_ = 0;
  // the writer's and waiter's own copies (never read back from the segment)
  std::uint64_t command_sequence_ = 0;
  std::uint32_t state_seen_ = 0;
  ShmErrors errors_;
};

// Read-only view of a run's segment for supervisors (the stride runner): reads the
// simulated time of the newest published state without attaching as a client.
class ShmObserver {
 public:
  // nullptr when the segment does not exist (yet), is not a valid stride segment, or is
  // not this user's alone (owner and mode checked as by the client).
  static std::unique_ptr<ShmObserver> TryOpen(const std::string& name);
  ~ShmObserver();
  // Stamp of the newest state (ns), or -1 before the first one.
  std::int64_t LatestStateStampNs() const;

 private:
  explicit ShmObserver(const ShmLayout* layout) : layout_(layout) {}
  const ShmLayout* layout_;
};

// Test hooks: a segment with an arbitrary version, to check the mismatch path; the whole
// segment of a server mapped for writing, to play a hostile or broken peer.
void CreateShmWithVersionForTest(const std::string& name, std::uint32_t version);
ShmLayout* MapShmForTest(const std::string& name);
void UnmapShmForTest(ShmLayout* layout);
void UnlinkShm(const std::string& name);

}  // namespace stride::hal
