// The real-time set-up of stride-controller (--lock-memory, --rt-priority N, --cpu C):
// what the process asks of the kernel, what that needs, and what every thread gets.
//
// - Memory (--lock-memory, LockMemory): mlockall(MCL_CURRENT | MCL_FUTURE), then the
//   calling (control) thread's stack is prefaulted: kStackPrefaultBytes below its frame
//   are touched once, so the loop never takes a page fault for stack it has not used
//   yet. Every page mapped now is then resident, and every later mapping (heap growth,
//   other threads' stacks) is made resident when it is mapped. The heap is not
//   prefaulted: the control thread does not allocate (the no-allocation tests), and what
//   the other threads allocate is resident from its mmap / brk on. Needs CAP_IPC_LOCK or
//   an unlimited RLIMIT_MEMLOCK (systemd: LimitMEMLOCK=infinity): under a finite limit
//   mlockall may succeed and a later allocation (a thread's 8 MiB stack) fail, so a
//   finite limit is refused up front.
// - The control thread (EnterControlThread, on the thread that runs the loop):
//   --rt-priority N: SCHED_FIFO with priority N in [1, 98] (99 is left to the kernel's
//   own threads); needs RLIMIT_RTPRIO >= N (systemd: LimitRTPRIO=N) or CAP_SYS_NICE.
//   --cpu C: affinity to CPU C alone; C must be one the process may run on (its
//   affinity mask, a cgroup cpuset); needs no privilege.
// - Every other thread (planner, perception, command server, any library's) created
//   after PrepareRealtime, by whichever thread (glibc's default thread attributes,
//   pthread_setattr_default_np): SCHED_OTHER, nice 0, below any SCHED_FIFO thread; with
//   --cpu on the allowed CPUs except C (on all of them when C is the only one).
//
// A soft RLIMIT_MEMLOCK / RLIMIT_RTPRIO below its hard limit is raised as far as needed
// (the process may). Whatever was asked for and cannot be had is a RealtimeError whose
// message names the option, what the kernel said, and what grants it (capability,
// limit, systemd key): stride-controller then exits 2 before it drives anything.
// Not real-time code (configure time), except CurrentThreadSchedule.
#pragma once

#include <sched.h>

#include <cstddef>
#include <optional>
#include <stdexcept>
#include <string>

namespace stride::app {

inline constexpr std::size_t kStackPrefaultBytes = 512 * 1024;
inline constexpr int kMinFifoPriority = 1, kMaxFifoPriority = 98;

struct RealtimeOptions {
  bool lock_memory = false;
  std::optional<int> fifo_priority;  // SCHED_FIFO priority of the control thread; none: SCHED_OTHER
  std::optional<int> cpu;            // the control thread's CPU; none: the process's mask
  bool any() const { return lock_memory || fifo_priority || cpu; }
};

class RealtimeError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// The values alone: priority in [kMinFifoPriority, kMaxFifoPriority], CPU in the
// process's affinity mask. Throws RealtimeError.
void CheckRealtimeOptions(const RealtimeOptions& options);

// Before any thread but the caller exists: checks the values, raises the soft limits,
// checks the permissions (a probe thread asks for the SCHED_FIFO priority and the CPU
// exactly as EnterControlThread will; RLIMIT_MEMLOCK / CAP_IPC_LOCK for --lock-memory),
// then sets the other threads' default attributes (above). Throws RealtimeError.
void PrepareRealtime(const RealtimeOptions& options);

// mlockall(MCL_CURRENT | MCL_FUTURE) and the stack prefault of the calling thread.
// Throws RealtimeError naming CAP_IPC_LOCK, RLIMIT_MEMLOCK and LimitMEMLOCK.
void LockMemory();

// The calling thread becomes the control thread: affinity to options.cpu, SCHED_FIFO at
// options.fifo_priority (each only when given). Throws RealtimeError.
void EnterControlThread(const RealtimeOptions& options);

// The calling thread's scheduling as the kernel reports it (sched_getscheduler,
// sched_getparam, sched_getaffinity). Real-time safe: no allocation, no throw.
struct ThreadSchedule {
  int policy = SCHED_OTHER;
  int priority = 0;
  cpu_set_t cpus{};
};
ThreadSchedule CurrentThreadSchedule();
// "SCHED_OTHER", "SCHED_FIFO", "SCHED_RR", "SCHED_BATCH", "SCHED_IDLE", "SCHED_DEADLINE" or "unknown"
const char* PolicyName(int policy);
// "0-3,6" (the CPUs of `cpus`, ranges joined)
std::string CpuList(const cpu_set_t& cpus);
// The process's locked memory [KiB] (VmLck of /proc/self/status); -1 when unknown.
long LockedMemoryKib();

}  // namespace stride::app
