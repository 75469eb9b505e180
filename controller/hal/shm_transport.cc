#include "hal/shm_transport.h"

#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <algorithm>
#include <cstring>
#include <ctime>
#include <thread>

namespace stride::hal {
namespace {

constexpr int kMaxReadRetries = 64;

timespec AbsoluteDeadline(std::int64_t timeout_ns) {
  const std::int64_t deadline = MonotonicNowNs() + timeout_ns;
  timespec ts;
  ts.tv_sec = deadline / 1000000000;
  ts.tv_nsec = deadline % 1000000000;
  return ts;
}

// Spins on sem_trywait (a user-space atomic) for up to kSpinNs before blocking in
// sem_clockwait on CLOCK_MONOTONIC: in lock-step the other side usually answers within
// microseconds, and waking a sleeping thread on a VM costs tens of microseconds.
constexpr std::int64_t kSpinNs = 50000;

bool WaitSemaphore(sem_t* sem, std::int64_t timeout_ns) {
  const std::int64_t spin_end = MonotonicNowNs() + std::min(timeout_ns, kSpinNs);
  do {
    if (sem_trywait(sem) == 0) return true;
#if defined(__x86_64__) || defined(__i386__)
    __builtin_ia32_pause();
#endif
  } while (MonotonicNowNs() < spin_end);
  const timespec deadline = AbsoluteDeadline(timeout_ns);
  while (true) {
    if (sem_clockwait(sem, CLOCK_MONOTONIC, &deadline) == 0) return true;
    if (errno == EINTR) continue;
    return false;  // ETIMEDOUT (or EINVAL, treated the same: nothing arrived)
  }
}

void Drain(sem_t* sem) {
  while (sem_trywait(sem) == 0) {
  }
}

ShmLayout* MapSegment(int fd, const std::string& name) {
  void* p = mmap(nullptr, sizeof(ShmLayout), PROT_READ | PROT_WRITE, MAP_SHARED, fd, 0);
  close(fd);
  if (p == MAP_FAILED) {
    throw HalError("shared memory '" + name + "': mmap failed: " + std::strerror(errno));
  }
  return static_cast<ShmLayout*>(p);
}

}  // namespace

template <typename T>
void SeqLocked<T>::Write(const T& v) {
  const std::uint64_t s = sequence.load(std::memory_order_relaxed);
  sequence.store(s + 1, std::memory_order_relaxed);
  std::atomic_thread_fence(std::memory_order_release);
  std::memcpy(static_cast<void*>(&value), &v, sizeof(T));
  sequence.store(s + 2, std::memory_order_release);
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

const char* ToString(SyncMode mode) {
  return mode == SyncMode::kLockstep ? "lockstep" : "realtime";
}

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

// server

std::unique_ptr<ShmServer> ShmServer::Create(const std::string& name, SyncMode mode) {
  const int fd = shm_open(name.c_str(), O_CREAT | O_EXCL | O_RDWR, 0600);
  if (fd < 0) {
    throw HalError("shared memory '" + name + "': cannot create: " + std::strerror(errno));
  }
  if (ftruncate(fd, sizeof(ShmLayout)) != 0) {
    const int err = errno;
    close(fd);
    shm_unlink(name.c_str());
    throw HalError("shared memory '" + name + "': ftruncate failed: " + std::strerror(err));
  }
  ShmLayout* layout = MapSegment(fd, name);
  new (layout) ShmLayout();
  layout->version = kShmLayoutVersion;
  layout->layout_bytes = sizeof(ShmLayout);
  layout->mode = static_cast<std::uint32_t>(mode);
  if (sem_init(&layout->state_ready, 1, 0) != 0 || sem_init(&layout->command_ready, 1, 0) != 0) {
    munmap(layout, sizeof(ShmLayout));
    shm_unlink(name.c_str());
    throw HalError("shared memory '" + name + "': sem_init failed");
  }
  std::atomic_thread_fence(std::memory_order_release);
  reinterpret_cast<std::atomic<std::uint64_t>*>(&layout->magic)
      ->store(kShmMagic, std::memory_order_release);
  return std::unique_ptr<ShmServer>(new ShmServer(name, layout));
}

ShmServer::~ShmServer() {
  SignalShutdown();
  munmap(layout_, sizeof(ShmLayout));
  shm_unlink(name_.c_str());
}

void ShmServer::PublishState(const RobotState& state) {
  layout_->state.Write(state);
  sem_post(&layout_->state_ready);
}

void ShmServer::PublishDepthFrame(const DepthFrameHeader& header, const float* pixels) {
  const std::uint64_t k = layout_->depth_frames_written.load(std::memory_order_relaxed) + 1;
  DepthSlot& slot = layout_->depth[(k - 1) % kDepthSlots];
  const std::uint64_t s = slot.lock.load(std::memory_order_relaxed);
  slot.lock.store(s + 1, std::memory_order_relaxed);
  std::atomic_thread_fence(std::memory_order_release);
  slot.header = header;
  slot.header.sequence = k;
  const size_t n = static_cast<size_t>(header.width) * static_cast<size_t>(header.height);
  std::memcpy(slot.pixels, pixels, std::min<size_t>(n, kMaxDepthPixels) * sizeof(float));
  slot.lock.store(s + 2, std::memory_order_release);
  layout_->depth_frames_written.store(k, std::memory_order_release);
}

WaitResult ShmServer::WaitForCommand(std::int64_t timeout_ns, JointCommand& out) {
  if (!WaitSemaphore(&layout_->command_ready, timeout_ns)) return WaitResult::kTimeout;
  Drain(&layout_->command_ready);
  return layout_->command.Read(out) ? WaitResult::kReady : WaitResult::kTimeout;
}

bool ShmServer::LatestCommand(JointCommand& out) {
  Drain(&layout_->command_ready);
  if (layout_->command.sequence.load(std::memory_order_acquire) == 0) return false;
  return layout_->command.Read(out);
}

void ShmServer::Heartbeat() {
  layout_->server_heartbeat_ns.store(MonotonicNowNs(), std::memory_order_relaxed);
}

bool ShmServer::client_attached() const {
  return layout_->client_attached.load(std::memory_order_acquire) != 0;
}

std::int64_t ShmServer::ClientHeartbeatAgeNs() const {
  const std::int64_t beat = layout_->client_heartbeat_ns.load(std::memory_order_relaxed);
  if (beat == 0) return INT64_MAX;
  return MonotonicNowNs() - beat;
}

void ShmServer::SignalShutdown() {
  layout_->shutdown.store(1, std::memory_order_release);
  sem_post(&layout_->state_ready);
}

// client

std::unique_ptr<ShmClient> ShmClient::Open(const std::string& name, double connect_timeout_s) {
  const std::int64_t deadline =
      MonotonicNowNs() + static_cast<std::int64_t>(connect_timeout_s * 1e9);
  int fd = -1;
  while (true) {
    fd = shm_open(name.c_str(), O_RDWR, 0600);
    if (fd >= 0) {
      struct stat st;
      if (fstat(fd, &st) == 0 && st.st_size >= static_cast<off_t>(sizeof(std::uint64_t) * 2)) {
        // the magic is written last: wait until the server has finished initialising
        void* p = mmap(nullptr, sizeof(std::uint64_t) * 2, PROT_READ, MAP_SHARED, fd, 0);
        if (p != MAP_FAILED) {
          const auto* head = static_cast<const std::uint64_t*>(p);
          const std::uint64_t magic =
              reinterpret_cast<const std::atomic<std::uint64_t>*>(head)->load(
                  std::memory_order_acquire);
          const std::uint32_t version = static_cast<std::uint32_t>(head[1] & 0xffffffffu);
          munmap(p, sizeof(std::uint64_t) * 2);
          if (magic == kShmMagic) {
            if (version != kShmLayoutVersion) {
              close(fd);
              throw HalError("shared memory '" + name + "': layout version " +
                             std::to_string(version) + " but this binary speaks version " +
                             std::to_string(kShmLayoutVersion) +
                             " (rebuild stride-sim and stride-controller together)");
            }
            if (st.st_size < static_cast<off_t>(sizeof(ShmLayout))) {
              close(fd);
              throw HalError("shared memory '" + name + "': segment is smaller than the layout");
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
      throw HalError("shared memory '" + name + "': no simulator appeared within " +
                     std::to_string(connect_timeout_s) + " s (is stride-sim running?)");
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  ShmLayout* layout = MapSegment(fd, name);
  layout->client_attached.store(1, std::memory_order_release);
  layout->client_heartbeat_ns.store(MonotonicNowNs(), std::memory_order_relaxed);
  return std::unique_ptr<ShmClient>(new ShmClient(name, layout));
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
    if (!WaitSemaphore(&layout_->state_ready, remaining)) {
      return layout_->shutdown.load(std::memory_order_acquire) ? WaitResult::kShutdown
                                                              : WaitResult::kTimeout;
    }
    Drain(&layout_->state_ready);
    if (layout_->shutdown.load(std::memory_order_acquire)) return WaitResult::kShutdown;
    if (layout_->state.Read(out) && out.sequence != last_state_sequence_) {
      last_state_sequence_ = out.sequence;
      return WaitResult::kReady;
    }
  }
}

void ShmClient::SendCommand(const JointCommand& command) {
  layout_->command.Write(command);
  sem_post(&layout_->command_ready);
}

bool ShmClient::ReadLatestDepthFrame(DepthFrameHeader& header, float* pixels,
                                     std::uint64_t& dropped) {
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

void ShmClient::Heartbeat() {
  layout_->client_heartbeat_ns.store(MonotonicNowNs(), std::memory_order_relaxed);
}

std::int64_t ShmClient::ServerHeartbeatAgeNs() const {
  return MonotonicNowNs() - layout_->server_heartbeat_ns.load(std::memory_order_relaxed);
}

std::unique_ptr<ShmObserver> ShmObserver::TryOpen(const std::string& name) {
  const int fd = shm_open(name.c_str(), O_RDONLY, 0600);
  if (fd < 0) return nullptr;
  struct stat st;
  if (fstat(fd, &st) != 0 || st.st_size < static_cast<off_t>(sizeof(ShmLayout))) {
    close(fd);
    return nullptr;
  }
  void* p = mmap(nullptr, sizeof(ShmLayout), PROT_READ, MAP_SHARED, fd, 0);
  close(fd);
  if (p == MAP_FAILED) return nullptr;
  const auto* layout = static_cast<const ShmLayout*>(p);
  const std::uint64_t magic = reinterpret_cast<const std::atomic<std::uint64_t>*>(&layout->magic)
                                  ->load(std::memory_order_acquire);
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
  if (fd < 0 || ftruncate(fd, sizeof(ShmLayout)) != 0) {
    throw HalError("shared memory '" + name + "': cannot create test segment");
  }
  ShmLayout* layout = MapSegment(fd, name);
  layout->version = version;
  layout->layout_bytes = sizeof(ShmLayout);
  layout->magic = kShmMagic;
  munmap(layout, sizeof(ShmLayout));
}

void UnlinkShm(const std::string& name) { shm_unlink(name.c_str()); }

}  // namespace stride::hal
