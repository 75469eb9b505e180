// A "something new" signal between two processes over shared memory: an event counter
// that the writer bumps and a waiter compares with the value it saw last, with a
// futex(2) to sleep on. It replaces POSIX semaphores in the segment because the peer
// can write every byte of it: glibc aborts the process ("The futex facility returned
// an unexpected error code") when a sem_t's internals are overwritten, and sem_post
// fails with EOVERFLOW once a peer set its value to SEM_VALUE_MAX. Here the shared part
// is one 32-bit counter (any value is valid, wrap-around is harmless), the value last
// seen is kept privately by the waiter, the futex flags come from this process, and
// every error of the system call is returned as a status.
//
// A peer that scribbles on the counter can only cause a spurious wake-up (the waiter
// then finds no new data and waits again) or a missed one (the waiter times out: a
// stale state, which the controller treats as a lost link).
//
// Real-time safety: Post and Wait do not allocate, lock or throw.
#pragma once

#include <atomic>
#include <cstdint>

namespace stride::hal {

struct ShmEvent {
  std::atomic<std::uint32_t> count{0};
};
static_assert(std::atomic<std::uint32_t>::is_always_lock_free);
static_assert(sizeof(ShmEvent) == sizeof(std::uint32_t));

enum class EventWait { kReady, kTimeout, kError };

struct EventWaitResult {
  EventWait status = EventWait::kTimeout;
  int error = 0;  // errno of the failed futex call for kError
};

// Bumps the counter and wakes every waiter. Returns 0, or the errno of the failed wake
// (the counter is bumped either way, so a waiter still sees it when its wait times out
// or it polls again).
int PostEvent(ShmEvent& event);

// Waits until the counter differs from `seen` (then `seen` takes its value), at most
// `timeout_ns` (<= 0: only checks). Spins for up to `spin_ns` first: in lock-step the
// other side usually answers within microseconds, and waking a sleeping thread on a VM
// costs tens of microseconds. EINTR and EAGAIN are retried; every other futex error is
// kError with its errno.
EventWaitResult WaitEvent(ShmEvent& event, std::uint32_t& seen, std::int64_t timeout_ns, std::int64_t spin_ns);

// Test hook: the futex system call (FUTEX_WAIT_BITSET / FUTEX_WAKE, shared) is made
// through this function; a test may install one that fails, to check the error paths.
// nullptr restores the system call. Not thread-safe: set it before the waiters run.
using FutexCall = long (*)(std::uint32_t* address, int op, std::uint32_t value, const void* timeout);
void SetFutexCallForTest(FutexCall call);

}  // namespace stride::hal
