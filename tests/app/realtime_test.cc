// app/realtime.h: option values are checked with messages naming the option; what the
// kernel refuses names the capability and the limit that grant it; as root the control
// thread gets SCHED_FIFO and its CPU and the threads created afterwards (even by the
// control thread) are SCHED_OTHER off that CPU, as /proc/self/task/<tid> reports them.
#include "app/realtime.h"

#include <linux/capability.h>
#include <pthread.h>
#include <sys/mman.h>
#include <sys/resource.h>
#include <sys/syscall.h>
#include <sys/wait.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <fstream>
#include <functional>
#include <sstream>
#include <string>
#include <thread>

namespace stride::app {
namespace {

std::string ErrorOf(const RealtimeOptions& options) {
  try {
    CheckRealtimeOptions(options);
  } catch (const RealtimeError& e) {
    return e.what();
  }
  return "";
}

cpu_set_t Allowed() {
  cpu_set_t cpus;
  sched_getaffinity(0, sizeof(cpus), &cpus);
  return cpus;
}

int FirstAllowedCpu() {
  const cpu_set_t cpus = Allowed();
  for (int cpu = 0; cpu < CPU_SETSIZE; ++cpu) {
    if (CPU_ISSET(cpu, &cpus)) return cpu;
  }
  return -1;
}

// What the kernel says of one thread: fields 40 (rt_priority) and 41 (policy) of
// /proc/self/task/<tid>/stat, Cpus_allowed_list of its status.
struct TaskView {
  int policy = -1, rt_priority = -1;
  std::string cpus;
};
TaskView ViewTask(pid_t tid) {
  TaskView view;
  std::ifstream stat("/proc/self/task/" + std::to_string(tid) + "/stat");
  std::string text((std::istreambuf_iterator<char>(stat)), std::istreambuf_iterator<char>());
  std::istringstream fields(text.substr(text.rfind(')') + 2));  // field 3 on
  std::string field;
  for (int n = 3; fields >> field; ++n) {
    if (n == 40) view.rt_priority = std::stoi(field);
    if (n == 41) view.policy = std::stoi(field);
  }
  std::ifstream status("/proc/self/task/" + std::to_string(tid) + "/status");
  for (std::string line; std::getline(status, line);) {
    if (line.rfind("Cpus_allowed_list:", 0) == 0) view.cpus = line.substr(line.find_first_not_of(" \t", 18));
  }
  return view;
}
pid_t ThisTid() { return static_cast<pid_t>(syscall(SYS_gettid)); }

// the calling thread without `capability` in its effective set (capabilities are per thread)
void DropEffectiveCapability(int capability) {
  __user_cap_header_struct header{_LINUX_CAPABILITY_VERSION_3, 0};
  __user_cap_data_struct data[2]{};
  if (syscall(SYS_capget, &header, data) != 0) return;
  data[capability / 32].effective &= ~(1u << (capability % 32));
  syscall(SYS_capset, &header, data);
}

// runs `f` in a forked child (its limits and capabilities changes stay there); its result
std::string InChildProcess(const std::function<std::string()>& f) {
  int fds[2];
  if (pipe(fds) != 0) return "pipe failed";
  const pid_t child = fork();
  if (child == 0) {
    close(fds[0]);
    const std::string result = f();
    const ssize_t written = write(fds[1], result.data(), result.size());
    _exit(written == static_cast<ssize_t>(result.size()) ? 0 : 1);
  }
  close(fds[1]);
  std::string result;
  char buffer[512];
  for (ssize_t n; (n = read(fds[0], buffer, sizeof(buffer))) > 0;) result.append(buffer, static_cast<std::size_t>(n));
  close(fds[0]);
  int status = 0;
  waitpid(child, &status, 0);
  return result;
}

// PrepareRealtime with --lock-memory alone: its error, or "" when it was granted
std::string LockMemoryError() {
  RealtimeOptions o;
  o.lock_memory = true;
  try {
    PrepareRealtime(o);
  } catch (const RealtimeError& e) {
    return e.what();
  }
  return "";
}

// restores the process's default thread attributes (inherit the creator's scheduling)
struct DefaultThreadAttributesRestorer {
  ~DefaultThreadAttributesRestorer() {
    pthread_attr_t plain;
    pthread_attr_init(&plain);
    pthread_setattr_default_np(&plain);
    pthread_attr_destroy(&plain);
  }
};

TEST(Realtime, OptionValuesOutOfRangeAreNamed) {
  for (int priority : {0, 99, -5}) {
    RealtimeOptions o;
    o.fifo_priority = priority;
    const std::string error = ErrorOf(o);
    EXPECT_NE(error.find("--rt-priority " + std::to_string(priority) + ": must be in [1, 98]"), std::string::npos)
        << error;
  }
  int outside = -1;
  const cpu_set_t allowed = Allowed();
  for (int cpu = 0; cpu < CPU_SETSIZE && outside < 0; ++cpu) {
    if (!CPU_ISSET(cpu, &allowed)) outside = cpu;
  }
  for (int cpu : {-1, outside, CPU_SETSIZE, 100000}) {
    RealtimeOptions o;
    o.cpu = cpu;
    const std::string error = ErrorOf(o);
    EXPECT_NE(error.find("--cpu " + std::to_string(cpu) + ": not a CPU this process may run on"), std::string::npos)
        << error;
    EXPECT_NE(error.find("may use CPUs " + CpuList(allowed)), std::string::npos) << error;
  }
  RealtimeOptions fine;
  fine.fifo_priority = 1;
  EXPECT_EQ(ErrorOf(fine), "");
  fine.fifo_priority = 98;
  fine.cpu = FirstAllowedCpu();
  EXPECT_EQ(ErrorOf(fine), "");
}

TEST(Realtime, CpuListJoinsRanges) {
  cpu_set_t cpus;
  CPU_ZERO(&cpus);
  EXPECT_EQ(CpuList(cpus), "");
  for (int cpu : {0, 1, 2, 3, 6, 8, 9}) CPU_SET(cpu, &cpus);
  EXPECT_EQ(CpuList(cpus), "0-3,6,8-9");
}

TEST(Realtime, ARefusedPriorityNamesTheLimitAndTheCapability) {
  if (geteuid() != 0) GTEST_SKIP() << "needs root: the test drops CAP_SYS_NICE from a thread that has it";
  rlimit saved{};
  getrlimit(RLIMIT_RTPRIO, &saved);
  rlimit none = saved;
  none.rlim_cur = 0;
  ASSERT_EQ(setrlimit(RLIMIT_RTPRIO, &none), 0);
  std::string error;
  std::thread unprivileged([&] {
    DropEffectiveCapability(CAP_SYS_NICE);
    RealtimeOptions o;
    o.fifo_priority = 10;
    try {
      EnterControlThread(o);
    } catch (const RealtimeError& e) {
      error = e.what();
    }
  });
  unprivileged.join();
  setrlimit(RLIMIT_RTPRIO, &saved);
  for (const char* part : {"--rt-priority 10: SCHED_FIFO priority 10 for the control thread was refused",
                           "RLIMIT_RTPRIO >= 10 (now 0", "LimitRTPRIO=10", "ulimit -r 10", "CAP_SYS_NICE"}) {
    EXPECT_NE(error.find(part), std::string::npos) << part << " not in: " << error;
  }
}

TEST(Realtime, LockMemoryUnderAFiniteLimitIsRefusedUpFront) {
  if (geteuid() != 0) GTEST_SKIP() << "needs root: the test drops CAP_IPC_LOCK from a process that has it";
  // in a child process: a lowered hard limit cannot be raised again without CAP_SYS_RESOURCE
  const std::string error = InChildProcess([] {
    const rlimit small{64 * 1024, 64 * 1024};
    if (setrlimit(RLIMIT_MEMLOCK, &small) != 0) return std::string("setrlimit failed");
    DropEffectiveCapability(CAP_IPC_LOCK);
    const std::string refused = LockMemoryError();
    return refused.empty() ? std::string("accepted") : refused;
  });
  for (const char* part : {"--lock-memory: RLIMIT_MEMLOCK is 64 KiB (hard 64)", "CAP_IPC_LOCK", "LimitMEMLOCK=infinity",
                           "ulimit -l unlimited"}) {
    EXPECT_NE(error.find(part), std::string::npos) << part << " not in: " << error;
  }
  // a soft limit below an unlimited hard one is raised: the process may have it
  const std::string raised = InChildProcess([] {
    rlimit limit{};
    getrlimit(RLIMIT_MEMLOCK, &limit);
    if (limit.rlim_max != RLIM_INFINITY) return std::string("hard limit finite");
    limit.rlim_cur = 64 * 1024;
    setrlimit(RLIMIT_MEMLOCK, &limit);
    DropEffectiveCapability(CAP_IPC_LOCK);
    const std::string refused = LockMemoryError();
    if (!refused.empty()) return refused;
    getrlimit(RLIMIT_MEMLOCK, &limit);
    return std::string(limit.rlim_cur == RLIM_INFINITY ? "raised" : "not raised");
  });
  if (raised != "hard limit finite") {
    EXPECT_EQ(raised, "raised");
  }
}

TEST(Realtime, TheControlThreadGetsFifoAndItsCpuTheOthersDoNot) {
  if (geteuid() != 0) GTEST_SKIP() << "needs root (or CAP_SYS_NICE) for SCHED_FIFO";
  const cpu_set_t allowed = Allowed();
  int control_cpu = -1;  // the last allowed CPU: on a machine with several, the others keep some
  for (int cpu = 0; cpu < CPU_SETSIZE; ++cpu) {
    if (CPU_ISSET(cpu, &allowed)) control_cpu = cpu;
  }
  RealtimeOptions o;
  o.fifo_priority = 10;
  o.cpu = control_cpu;
  DefaultThreadAttributesRestorer restore;
  PrepareRealtime(o);
  TaskView control, created_by_control;
  ThreadSchedule reported;
  std::thread control_thread([&] {
    EnterControlThread(o);
    reported = CurrentThreadSchedule();
    control = ViewTask(ThisTid());
    // a thread the control thread starts (as Run starts the planner and perception threads)
    std::thread helper([&] { created_by_control = ViewTask(ThisTid()); });
    helper.join();
  });
  control_thread.join();
  EXPECT_EQ(control.policy, SCHED_FIFO);
  EXPECT_EQ(control.rt_priority, 10);
  EXPECT_EQ(control.cpus, std::to_string(control_cpu));
  EXPECT_EQ(reported.policy, SCHED_FIFO);
  EXPECT_EQ(reported.priority, 10);
  EXPECT_EQ(CpuList(reported.cpus), std::to_string(control_cpu));
  EXPECT_STREQ(PolicyName(reported.policy), "SCHED_FIFO");
  EXPECT_EQ(created_by_control.policy, SCHED_OTHER);
  EXPECT_EQ(created_by_control.rt_priority, 0);
  cpu_set_t rest = allowed;
  CPU_CLR(control_cpu, &rest);
  EXPECT_EQ(created_by_control.cpus, CPU_COUNT(&rest) > 0 ? CpuList(rest) : CpuList(allowed));
}

TEST(Realtime, LockMemoryLocksAndReportsIt) {
#if defined(__SANITIZE_ADDRESS__)
  GTEST_SKIP() << "AddressSanitizer maps terabytes of shadow memory: mlockall cannot lock them";
#endif
  if (geteuid() != 0) GTEST_SKIP() << "needs root (CAP_IPC_LOCK) to lock the test process's memory";
  LockMemory();
  EXPECT_GT(LockedMemoryKib(), static_cast<long>(kStackPrefaultBytes / 1024));
  munlockall();
  EXPECT_EQ(LockedMemoryKib(), 0);
}

}  // namespace
}  // namespace stride::app
