#include "app/realtime.h"

#include <linux/capability.h>
#include <pthread.h>
#include <sys/mman.h>
#include <sys/resource.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <fstream>
#include <thread>

namespace stride::app {
namespace {

bool HasEffectiveCapability(int capability) {
  __user_cap_header_struct header{_LINUX_CAPABILITY_VERSION_3, 0};
  __user_cap_data_struct data[2]{};
  if (syscall(SYS_capget, &header, data) != 0) return false;
  return (data[capability / 32].effective & (1u << (capability % 32))) != 0;
}

std::string LimitText(rlim_t value, rlim_t unit) {
  return value == RLIM_INFINITY ? "unlimited" : std::to_string(value / unit);
}

cpu_set_t AllowedCpus() {
  cpu_set_t cpus;
  CPU_ZERO(&cpus);
  if (sched_getaffinity(0, sizeof(cpus), &cpus) != 0) CPU_ZERO(&cpus);
  return cpus;
}

// The soft limit raised to `wanted` when the hard limit allows it (the process may).
void RaiseSoftLimit(int resource, rlim_t wanted) {
  rlimit limit{};
  if (getrlimit(resource, &limit) != 0 || limit.rlim_cur == RLIM_INFINITY) return;
  if (wanted != RLIM_INFINITY && limit.rlim_cur >= wanted) return;
  if (limit.rlim_max != RLIM_INFINITY && (wanted == RLIM_INFINITY || limit.rlim_max < wanted)) return;
  limit.rlim_cur = wanted;
  setrlimit(resource, &limit);
}

std::string MemlockLimitText() {
  rlimit limit{};
  getrlimit(RLIMIT_MEMLOCK, &limit);
  return "RLIMIT_MEMLOCK is " + LimitText(limit.rlim_cur, 1024) + " KiB (hard " + LimitText(limit.rlim_max, 1024) + ")";
}

// The calling thread's affinity to `cpu` and SCHED_FIFO at `priority` (each when
// given); an empty string when both were granted, else what went wrong and what grants it.
std::string ApplyControlThread(const RealtimeOptions& options) {
  if (options.cpu) {
    cpu_set_t one;
    CPU_ZERO(&one);
    CPU_SET(*options.cpu, &one);
    if (sched_setaffinity(0, sizeof(one), &one) != 0) {
      return "--cpu " + std::to_string(*options.cpu) + ": sched_setaffinity failed (" + std::strerror(errno) +
             "): the CPU is not in this process's cpuset";
    }
  }
  if (options.fifo_priority) {
    const int n = *options.fifo_priority;
    sched_param param{};
    param.sched_priority = n;
    if (const int error = pthread_setschedparam(pthread_self(), SCHED_FIFO, &param); error != 0) {
      rlimit limit{};
      getrlimit(RLIMIT_RTPRIO, &limit);
      const std::string wanted = std::to_string(n);
      return "--rt-priority " + wanted + ": SCHED_FIFO priority " + wanted + " for the control thread was refused (" +
             std::strerror(error) + "): it needs RLIMIT_RTPRIO >= " + wanted + " (now " + LimitText(limit.rlim_cur, 1) +
             ", hard " + LimitText(limit.rlim_max, 1) + "; systemd: LimitRTPRIO=" + wanted + ", shell: ulimit -r " +
             wanted +
             ") or CAP_SYS_NICE; a container or a cgroup without a real-time budget (cpu.rt_runtime_us) "
             "refuses it even then";
    }
  }
  return {};
}

// every page of kStackPrefaultBytes below the caller's frame written once
[[gnu::noinline]] void PrefaultStack() {
  unsigned char stack[kStackPrefaultBytes];
  std::memset(stack, 0, sizeof(stack));
  asm volatile("" : : "r"(stack) : "memory");  // the writes are not optimised away
}

}  // namespace

void CheckRealtimeOptions(const RealtimeOptions& options) {
  if (options.fifo_priority &&
      (*options.fifo_priority < kMinFifoPriority || *options.fifo_priority > kMaxFifoPriority)) {
    throw RealtimeError("--rt-priority " + std::to_string(*options.fifo_priority) + ": must be in [" +
                        std::to_string(kMinFifoPriority) + ", " + std::to_string(kMaxFifoPriority) +
                        "] (the SCHED_FIFO priority of the control thread; 99 is left to the kernel's own threads)");
  }
  if (options.cpu) {
    const cpu_set_t allowed = AllowedCpus();
    const int cpu = *options.cpu;
    if (cpu < 0 || cpu >= CPU_SETSIZE || !CPU_ISSET(cpu, &allowed)) {
      throw RealtimeError("--cpu " + std::to_string(cpu) + ": not a CPU this process may run on (it may use CPUs " +
                          CpuList(allowed) + ": its affinity mask, e.g. taskset, and its cgroup's cpuset)");
    }
  }
}

void PrepareRealtime(const RealtimeOptions& options) {
  CheckRealtimeOptions(options);
  if (options.lock_memory && !HasEffectiveCapability(CAP_IPC_LOCK)) {
    RaiseSoftLimit(RLIMIT_MEMLOCK, RLIM_INFINITY);
    rlimit limit{};
    getrlimit(RLIMIT_MEMLOCK, &limit);
    if (limit.rlim_cur != RLIM_INFINITY) {
      throw RealtimeError("--lock-memory: " + MemlockLimitText() +
                          " and the process lacks CAP_IPC_LOCK: with a finite limit mlockall(MCL_FUTURE) makes a "
                          "later allocation fail (a thread's stack alone is 8 MiB); make the limit unlimited "
                          "(systemd: LimitMEMLOCK=infinity, shell: ulimit -l unlimited) or grant CAP_IPC_LOCK");
    }
  }
  if (options.fifo_priority) RaiseSoftLimit(RLIMIT_RTPRIO, static_cast<rlim_t>(*options.fifo_priority));
  if (options.fifo_priority || options.cpu) {
    // asked exactly as EnterControlThread will ask, by a thread that ends at once
    std::string refused;
    std::thread probe([&] { refused = ApplyControlThread(options); });
    probe.join();
    if (!refused.empty()) throw RealtimeError(refused);
  }
  // every thread created from now on, by any thread: SCHED_OTHER, off the control CPU
  pthread_attr_t others;
  pthread_attr_init(&others);
  int error = 0;
  if (options.fifo_priority) {
    sched_param param{};
    param.sched_priority = 0;
    error = pthread_attr_setinheritsched(&others, PTHREAD_EXPLICIT_SCHED);
    if (error == 0) error = pthread_attr_setschedpolicy(&others, SCHED_OTHER);
    if (error == 0) error = pthread_attr_setschedparam(&others, &param);
  }
  if (error == 0 && options.cpu) {
    cpu_set_t rest = AllowedCpus();
    CPU_CLR(*options.cpu, &rest);
    if (CPU_COUNT(&rest) > 0) error = pthread_attr_setaffinity_np(&others, sizeof(rest), &rest);
  }
  if (error == 0 && (options.fifo_priority || options.cpu)) error = pthread_setattr_default_np(&others);
  pthread_attr_destroy(&others);
  if (error != 0) {
    throw RealtimeError(std::string("the other threads' default scheduling (pthread_setattr_default_np) failed: ") +
                        std::strerror(error));
  }
}

void LockMemory() {
  if (mlockall(MCL_CURRENT | MCL_FUTURE) != 0) {
    const int error = errno;
    throw RealtimeError(std::string("--lock-memory: mlockall failed (") + std::strerror(error) +
                        "): " + MemlockLimitText() +
                        "; it needs CAP_IPC_LOCK or an unlimited RLIMIT_MEMLOCK (systemd: LimitMEMLOCK=infinity, "
                        "shell: ulimit -l unlimited)");
  }
  PrefaultStack();
}

void EnterControlThread(const RealtimeOptions& options) {
  if (const std::string refused = ApplyControlThread(options); !refused.empty()) throw RealtimeError(refused);
}

ThreadSchedule CurrentThreadSchedule() {
  ThreadSchedule s;
  const int policy = sched_getscheduler(0);
  s.policy = policy < 0 ? -1 : policy & ~SCHED_RESET_ON_FORK;
  sched_param param{};
  if (sched_getparam(0, &param) == 0) s.priority = param.sched_priority;
  CPU_ZERO(&s.cpus);
  if (sched_getaffinity(0, sizeof(s.cpus), &s.cpus) != 0) CPU_ZERO(&s.cpus);
  return s;
}

const char* PolicyName(int policy) {
  switch (policy) {
    case SCHED_OTHER: return "SCHED_OTHER";
    case SCHED_FIFO: return "SCHED_FIFO";
    case SCHED_RR: return "SCHED_RR";
    case SCHED_BATCH: return "SCHED_BATCH";
    case SCHED_IDLE: return "SCHED_IDLE";
#ifdef SCHED_DEADLINE
    case SCHED_DEADLINE: return "SCHED_DEADLINE";
#endif
    default: return "unknown";
  }
}

std::string CpuList(const cpu_set_t& cpus) {
  std::string out;
  for (int cpu = 0; cpu < CPU_SETSIZE; ++cpu) {
    if (!CPU_ISSET(cpu, &cpus)) continue;
    int last = cpu;
    while (last + 1 < CPU_SETSIZE && CPU_ISSET(last + 1, &cpus)) ++last;
    if (!out.empty()) out += ',';
    out += std::to_string(cpu);
    if (last > cpu) out += '-' + std::to_string(last);
    cpu = last;
  }
  return out;
}

}  // namespace stride::app

namespace stride::app {

long LockedMemoryKib() {
  std::ifstream status("/proc/self/status");
  for (std::string line; std::getline(status, line);) {
    if (line.rfind("VmLck:", 0) == 0) return std::stol(line.substr(6));
  }
  return -1;
}

}  // namespace stride::app
