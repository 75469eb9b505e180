#include "hal/shm_transport.h"

#include <fcntl.h>
#include <sys/mman.h>
#include <sys/random.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <cstddef>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <thread>

namespace stride::hal {
namespace {

constexpr int kMaxReadRetries = 64;
constexpr std::int64_t kSpinNs = 50000;  // see WaitEvent

ShmLayout* MapSegment(int fd, const std::string& name) {
  void* p = mmap(nullptr, sizeof(ShmLayout), PROT_READ | PROT_WRITE, MAP_SHARED, fd, 0);
  const int err = errno;
  close(fd);
  if (p == MAP_FAILED) {
    throw HalError("shared memory '" + name + "': mmap failed: " + std::strerror(err));
  }
  return static_cast<ShmLayout*>(p);
}

// "" when the object behind `fd` is this user's alone; otherwise what is wrong with it
// (a planted object: another user's, or one that group / others may open)
std::string OwnershipProblem(int fd) {
  struct stat st {};
  if (fstat(fd, &st) != 0) return std::string("cannot be inspected: ") + std::strerror(errno);
  if (!S_ISREG(st.st_mode)) return "is not a shared-memory object";
  if (st.st_uid != geteuid()) {
    return "is owned by uid " + std::to_string(st.st_uid) + ", not by this user (uid " + std::to_string(geteuid()) +
           ")";
  }
  if ((st.st_mode & 077) != 0) {
    char mode[8];
    std::snprintf(mode, sizeof(mode), "%04o", static_cast<unsigned>(st.st_mode & 07777));
    return std::string("has mode ") + mode + ": group or others may open it (must be 0600)";
  }
  return "";
}

// now - `stamp_ns` for a stamp the peer wrote, which may be any value: a stamp so far in
// the past that the difference overflows is as old as can be (INT64_MAX)
std::int64_t AgeNs(std::int64_t stamp_ns) {
  std::int64_t age = 0;
  if (__builtin_sub_overflow(MonotonicNowNs(), stamp_ns, &age)) return INT64_MAX;
  return age;
}

}  // namespace

// ShmClient::Open reads these three words before it maps the whole layout
static_assert(offsetof(ShmLayout, version) == 8 && offsetof(ShmLayout, mode) == 16);

template <typename T>
void SeqLocked<T>::Write(const T& v, std::uint64_t& writer_sequence) {
  const std::uint64_t s = writer_sequence;
  sequence.store(s + 1, std::memory_order_relaxed);
  std::atomic_thread_fence(std::memory_order_release);
  std::memcpy(static_cast<void*>(&value), &v, sizeof(T));
  sequence.store(s + 2, std::memory_order_release);
  writer_sequence = s + 2;
}

template <typename T>
bool SeqLocked<T>::Read(T& out) const {
  for (int i = 0; i < kMaxReadRetries; ++i) {
    const std::uint64_t s1 = sequence.load(std::memory_order_acquire);
    if (s1 & 1u) continue;
    std::memcpy(static_cast<void*>(&out), &value, sizeof(T));
    std::atomic_thread_fence(std::memory_order_acquire);
    if (sequence.load(std::memory_order_relaxed) == s1) return true;
  }
  return false;
}

template struct SeqLocked<RobotState>;
template struct SeqLocked<JointCommand>;

const char* ToString(SyncMode mode) { return mode == SyncMode::kLockstep ? "lockstep" : "realtime"; }

SyncMode ParseSyncMode(const std::string& text) {
  if (text == "lockstep") return SyncMode::kLockstep;
  if (text == "realtime") return SyncMode::kRealtime;
  throw HalError("unknown sync mode '" + text + "' (known: lockstep, realtime)");
}

std::int64_t MonotonicNowNs() {
  timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1000000000 + ts.tv_nsec;
}

std::string MakeShmName() {
  static std::atomic<int> counter{0};  // several runs of one process (stride batch --jobs)
  std::uint64_t random = 0;
  auto* bytes = reinterpret_cast<unsigned char*>(&random);
  std::size_t got = 0;
  while (got < sizeof(random)) {
    const ssize_t n = getrandom(bytes + got, sizeof(random) - got, 0);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) throw HalError(std::string("shared memory name: getrandom failed: ") + std::strerror(errno));
    got += static_cast<std::size_t>(n);
  }
  char suffix[17];
  std::snprintf(suffix, sizeof(suffix), "%016llx", static_cast<unsigned long long>(random));
  return "/stride-" + std::to_string(getpid()) + "-" + std::to_string(++counter) + "-" + suffix;
}

void CheckShmName(const std::string& name) {
  const bool shape = name.size() >= 2 && name.size() <= 201 && name[0] == '/';
  const bool chars = std::all_of(name.begin() + (name.empty() ? 0 : 1), name.end(), [](char c) {
    return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '.' || c == '_' ||
           c == '-';
  });
  if (!shape || !chars || name == "/." || name == "/..") {
    throw HalError("shared memory name '" + name +
                   "' must be '/' followed by 1 to 200 characters of [A-Za-z0-9._-] (e.g. /stride-1234)");
  }
}

// server

std::unique_ptr<ShmServer> ShmServer::Create(const std::string& name, SyncMode mode) {
  CheckShmName(name);
  const int fd = shm_open(name.c_str(), O_CREAT | O_EXCL | O_RDWR, 0600);
  if (fd < 0) {
    throw HalError("shared memory '" + name + "': cannot create: " + std::strerror(errno));
  }
  auto fail = [&](const std::string& what) {
    close(fd);
    shm_unlink(name.c_str());
    throw HalError("shared memory '" + name + "': " + what);
  };
  // exactly 0600 whatever the umask (a narrower one would lock the client out)
  if (fchmod(fd, 0600) != 0) fail(std::string("fchmod failed: ") + std::strerror(errno));
  if (const std::string problem = OwnershipProblem(fd); !problem.empty()) fail(problem);
  if (ftruncate(fd, sizeof(ShmLayout)) != 0) fail(std::string("ftruncate failed: ") + std::strerror(errno));
  ShmLayout* layout = nullptr;
  try {
    layout = MapSegment(fd, name);
  } catch (const HalError&) {
    shm_unlink(name.c_str());
    throw;
  }
  new (layout) ShmLayout();
  layout->version = kShmLayoutVersion;
  layout->layout_bytes = sizeof(ShmLayout);
  layout->mode = static_cast<std::uint32_t>(mode);
  std::atomic_thread_fence(std::memory_order_release);
  reinterpret_cast<std::atomic<std::uint64_t>*>(&layout->magic)->store(kShmMagic, std::memory_order_release);
  return std::unique_ptr<ShmServer>(new ShmServer(name, layout));
}

ShmServer::~ShmServer() {
  SignalShutdown();
  munmap(layout_, sizeof(ShmLayout));
  shm_unlink(name_.c_str());
}

void ShmServer::Post(ShmEvent& event) {
  if (const int err = PostEvent(event); err != 0) {
    ++errors_.post_errors;
    errors_.last_errno = err;
  }
}

void ShmServer::PublishState(const RobotState& state) {
  layout_->state.Write(state, state_sequence_);
  Post(layout_->state_ready);
}

void ShmServer::PublishDepthFrame(const DepthFrameHeader& header, const float* pixels) {
  const std::uint64_t k = ++depth_frames_written_;
  const int index = static_cast<int>((k - 1) % kDepthSlots);
  DepthSlot& slot = layout_->depth[index];
  std::uint64_t& s = depth_slot_sequence_[index];
  slot.lock.store(s + 1, std::memory_order_relaxed);
  std::atomic_thread_fence(std::memory_order_release);
  slot.header = header;
  slot.header.sequence = k;
  const size_t n = static_cast<size_t>(std::clamp(header.width, 0, kMaxDepthWidth)) *
                   static_cast<size_t>(std::clamp(header.height, 0, kMaxDepthHeight));
  std::memcpy(slot.pixels, pixels, n * sizeof(float));
  s += 2;
  slot.lock.store(s, std::memory_order_release);
  layout_->depth_frames_written.store(k, std::memory_order_release);
}

WaitResult ShmServer::WaitForCommand(std::int64_t timeout_ns, JointCommand& out) {
  const EventWaitResult r = WaitEvent(layout_->command_ready, command_seen_, timeout_ns, kSpinNs);
  if (r.status == EventWait::kError) {
    ++errors_.wait_errors;
    errors_.last_errno = r.error;
    return WaitResult::kError;
  }
  if (r.status == EventWait::kTimeout) return WaitResult::kTimeout;
  return layout_->command.Read(out) ? WaitResult::kReady : WaitResult::kTimeout;
}

bool ShmServer::LatestCommand(JointCommand& out) {
  if (layout_->command.sequence.load(std::memory_order_acquire) == 0) return false;
  return layout_->command.Read(out);
}

void ShmServer::Heartbeat() { layout_->server_heartbeat_ns.store(MonotonicNowNs(), std::memory_order_relaxed); }

bool ShmServer::client_attached() const { return layout_->client_attached.load(std::memory_order_acquire) != 0; }

std::int64_t ShmServer::ClientHeartbeatAgeNs() const {
  const std::int64_t beat = layout_->client_heartbeat_ns.load(std::memory_order_relaxed);
  if (beat == 0) return INT64_MAX;
  return AgeNs(beat);
}

void ShmServer::SignalShutdown() {
  layout_->shutdown.store(1, std::memory_order_release);
  Post(layout_->state_ready);
}

// client

std::unique_ptr<ShmClient> ShmClient::Open(const std::string& name, double connect_timeout_s) {
  CheckShmName(name);
  const std::int64_t deadline = MonotonicNowNs() + static_cast<std::int64_t>(connect_timeout_s * 1e9);
  int fd = -1;
  std::uint32_t mode = 0;
  while (true) {
    fd = shm_open(name.c_str(), O_RDWR, 0600);
    if (fd >= 0) {
      // before anything is read from it: a planted object is refused at once
      if (const std::string problem = OwnershipProblem(fd); !problem.empty()) {
        close(fd);
        throw HalError("shared memory '" + name + "' " + problem + ": refusing to attach");
      }
      struct stat st;
      if (fstat(fd, &st) == 0 && st.st_size >= static_cast<off_t>(sizeof(std::uint64_t) * 3)) {
        // the magic is written last: wait until the server has finished initialising
        void* p = mmap(nullptr, sizeof(std::uint64_t) * 3, PROT_READ, MAP_SHARED, fd, 0);
        if (p != MAP_FAILED) {
          const auto* head = static_cast<const std::uint64_t*>(p);
          const std::uint64_t magic =
              reinterpret_cast<const std::atomic<std::uint64_t>*>(head)->load(std::memory_order_acquire);
          const auto* words = static_cast<const std::uint32_t*>(p);
          const std::uint32_t version = words[2];
          mode = words[4];
          munmap(p, sizeof(std::uint64_t) * 3);
          if (magic == kShmMagic) {
            if (version != kShmLayoutVersion) {
              close(fd);
              throw HalError("shared memory '" + name + "': layout version " + std::to_string(version) +
                             " but this binary speaks version " + std::to_string(kShmLayoutVersion) +
                             " (rebuild stride-sim and stride-controller together)");
            }
            if (st.st_size < static_cast<off_t>(sizeof(ShmLayout))) {
              close(fd);
              throw HalError("shared memory '" + name + "': segment is smaller than the layout");
            }
            if (mode != static_cast<std::uint32_t>(SyncMode::kLockstep) &&
                mode != static_cast<std::uint32_t>(SyncMode::kRealtime)) {
              close(fd);
              throw HalError("shared memory '" + name + "': unknown sync mode " + std::to_string(mode));
            }
            break;
          }
          if (magic != 0) {
            close(fd);
            throw HalError("shared memory '" + name + "': bad magic number (not a stride segment)");
          }
        }
      }
      close(fd);
      fd = -1;
    }
    if (MonotonicNowNs() > deadline) {
      throw HalError("shared memory '" + name + "': no simulator appeared within " + std::to_string(connect_timeout_s) +
                     " s (is stride-sim running?)");
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  ShmLayout* layout = MapSegment(fd, name);
  layout->client_attached.store(1, std::memory_order_release);
  layout->client_heartbeat_ns.store(MonotonicNowNs(), std::memory_order_relaxed);
  return std::unique_ptr<ShmClient>(new ShmClient(name, layout, static_cast<SyncMode>(mode)));
}

ShmClient::~ShmClient() {
  layout_->client_attached.store(0, std::memory_order_release);
  munmap(layout_, sizeof(ShmLayout));
}

WaitResult ShmClient::WaitForState(std::int64_t timeout_ns, RobotState& out) {
  const std::int64_t deadline = MonotonicNowNs() + timeout_ns;
  while (true) {
    if (layout_->shutdown.load(std::memory_order_acquire)) return WaitResult::kShutdown;
    const std::int64_t remaining = deadline - MonotonicNowNs();
    if (remaining <= 0) return WaitResult::kTimeout;
    const EventWaitResult r = WaitEvent(layout_->state_ready, state_seen_, remaining, kSpinNs);
    if (r.status == EventWait::kError) {
      ++errors_.wait_errors;
      errors_.last_errno = r.error;
      return WaitResult::kError;
    }
    if (layout_->shutdown.load(std::memory_order_acquire)) return WaitResult::kShutdown;
    if (r.status == EventWait::kTimeout) return WaitResult::kTimeout;
    if (layout_->state.Read(out) && out.sequence != last_state_sequence_) {
      last_state_sequence_ = out.sequence;
      return WaitResult::kReady;
    }
  }
}

bool ShmClient::shutdown_signalled() const { return layout_->shutdown.load(std::memory_order_acquire) != 0; }

void ShmClient::SendCommand(const JointCommand& command) {
  layout_->command.Write(command, command_sequence_);
  if (const int err = PostEvent(layout_->command_ready); err != 0) {
    ++errors_.post_errors;
    errors_.last_errno = err;
  }
}

bool ShmClient::ReadLatestDepthFrame(DepthFrameHeader& header, float* pixels, std::uint64_t& dropped) {
  const std::uint64_t k = layout_->depth_frames_written.load(std::memory_order_acquire);
  if (k == 0 || k == last_depth_frame_) return false;
  const DepthSlot& slot = layout_->depth[(k - 1) % kDepthSlots];
  for (int attempt = 0; attempt < kMaxReadRetries; ++attempt) {
    const std::uint64_t s1 = slot.lock.load(std::memory_order_acquire);
    if (s1 & 1u) continue;
    header = slot.header;
    const size_t n = static_cast<size_t>(std::clamp(header.width, 0, kMaxDepthWidth)) *
                     static_cast<size_t>(std::clamp(header.height, 0, kMaxDepthHeight));
    std::memcpy(pixels, slot.pixels, n * sizeof(float));
    std::atomic_thread_fence(std::memory_order_acquire);
    if (slot.lock.load(std::memory_order_relaxed) != s1) continue;
    if (header.sequence != k) return false;  // the writer lapped us mid-read
    if (last_depth_frame_ != 0 && k > last_depth_frame_ + 1) dropped += k - last_depth_frame_ - 1;
    last_depth_frame_ = k;
    return true;
  }
  return false;
}

void ShmClient::Heartbeat() { layout_->client_heartbeat_ns.store(MonotonicNowNs(), std::memory_order_relaxed); }

std::int64_t ShmClient::ServerHeartbeatAgeNs() const {
  return AgeNs(layout_->server_heartbeat_ns.load(std::memory_order_relaxed));
}

std::unique_ptr<ShmObserver> ShmObserver::TryOpen(const std::string& name) {
  const int fd = shm_open(name.c_str(), O_RDONLY, 0600);
  if (fd < 0) return nullptr;
  struct stat st;
  if (!OwnershipProblem(fd).empty() || fstat(fd, &st) != 0 || st.st_size < static_cast<off_t>(sizeof(ShmLayout))) {
    close(fd);
    return nullptr;
  }
  void* p = mmap(nullptr, sizeof(ShmLayout), PROT_READ, MAP_SHARED, fd, 0);
  close(fd);
  if (p == MAP_FAILED) return nullptr;
  const auto* layout = static_cast<const ShmLayout*>(p);
  const std::uint64_t magic =
      reinterpret_cast<const std::atomic<std::uint64_t>*>(&layout->magic)->load(std::memory_order_acquire);
  if (magic != kShmMagic || layout->version != kShmLayoutVersion) {
    munmap(p, sizeof(ShmLayout));
    return nullptr;
  }
  return std::unique_ptr<ShmObserver>(new ShmObserver(layout));
}

ShmObserver::~ShmObserver() { munmap(const_cast<ShmLayout*>(layout_), sizeof(ShmLayout)); }

std::int64_t ShmObserver::LatestStateStampNs() const {
  if (layout_->state.sequence.load(std::memory_order_acquire) == 0) return -1;
  RobotState state;
  return layout_->state.Read(state) ? state.stamp_ns : -1;
}

void CreateShmWithVersionForTest(const std::string& name, std::uint32_t version) {
  const int fd = shm_open(name.c_str(), O_CREAT | O_EXCL | O_RDWR, 0600);
  if (fd < 0 || fchmod(fd, 0600) != 0 || ftruncate(fd, sizeof(ShmLayout)) != 0) {
    throw HalError("shared memory '" + name + "': cannot create test segment");
  }
  ShmLayout* layout = MapSegment(fd, name);
  layout->version = version;
  layout->layout_bytes = sizeof(ShmLayout);
  layout->magic = kShmMagic;
  munmap(layout, sizeof(ShmLayout));
}

ShmLayout* MapShmForTest(const std::string& name) {
  const int fd = shm_open(name.c_str(), O_RDWR, 0600);
  if (fd < 0) throw HalError("shared memory '" + name + "': cannot open test mapping");
  return MapSegment(fd, name);
}

void UnmapShmForTest(ShmLayout* layout) { munmap(layout, sizeof(ShmLayout)); }

void UnlinkShm(const std::string& name) { shm_unlink(name.c_str()); }

}  // namespace stride::hal
