#include "hal/shm_event.h"

#include <linux/futex.h>
#include <sys/syscall.h>
#include <time.h>
#include <unistd.h>

#include <cerrno>
#include <climits>

namespace stride::hal {
namespace {

long SystemFutex(std::uint32_t* address, int op, std::uint32_t value, const void* timeout) {
  // shared futex (no FUTEX_PRIVATE_FLAG): the two sides are different processes
  return syscall(SYS_futex, address, op, value, timeout, nullptr, FUTEX_BITSET_MATCH_ANY);
}

FutexCall g_futex = SystemFutex;

std::int64_t NowNs() {
  timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1000000000 + ts.tv_nsec;
}

std::uint32_t* Word(ShmEvent& event) { return reinterpret_cast<std::uint32_t*>(&event.count); }

// true (and `seen` updated) when the counter moved
bool Moved(const ShmEvent& event, std::uint32_t& seen) {
  const std::uint32_t now = event.count.load(std::memory_order_acquire);
  if (now == seen) return false;
  seen = now;
  return true;
}

}  // namespace

int PostEvent(ShmEvent& event) {
  event.count.fetch_add(1, std::memory_order_acq_rel);
  if (g_futex(Word(event), FUTEX_WAKE, INT_MAX, nullptr) < 0) return errno;
  return 0;
}

EventWaitResult WaitEvent(ShmEvent& event, std::uint32_t& seen, std::int64_t timeout_ns, std::int64_t spin_ns) {
  const std::int64_t start = NowNs();
  const std::int64_t deadline = start + (timeout_ns > 0 ? timeout_ns : 0);
  const std::int64_t spin_end = start + (spin_ns < timeout_ns ? spin_ns : timeout_ns);
  // spin on the counter (a user-space load) before sleeping
  do {
    if (Moved(event, seen)) return {EventWait::kReady, 0};
#if defined(__x86_64__) || defined(__i386__)
    __builtin_ia32_pause();
#endif
  } while (NowNs() < spin_end);
  const timespec until{static_cast<time_t>(deadline / 1000000000), static_cast<long>(deadline % 1000000000)};
  while (true) {
    const std::uint32_t expected = event.count.load(std::memory_order_acquire);
    if (expected != seen) {
      seen = expected;
      return {EventWait::kReady, 0};
    }
    if (NowNs() >= deadline) return {EventWait::kTimeout, 0};
    // FUTEX_WAIT_BITSET: absolute CLOCK_MONOTONIC deadline; returns at once (EAGAIN) when
    // the counter is no longer `expected`
    if (g_futex(Word(event), FUTEX_WAIT_BITSET, expected, &until) == 0) continue;
    switch (errno) {
      case EAGAIN:
      case EINTR: continue;
      case ETIMEDOUT:
        if (Moved(event, seen)) return {EventWait::kReady, 0};
        return {EventWait::kTimeout, 0};
      default: return {EventWait::kError, errno};
    }
  }
}

void SetFutexCallForTest(FutexCall call) { g_futex = call ? call : SystemFutex; }

}  // namespace stride::hal
