// The master and the emulated slaves over real AF_PACKET raw sockets on the two ends
// of a veth pair, inside a private network namespace of a forked child (so the host's
// interfaces are never touched). Needs root (CAP_SYS_ADMIN for unshare, CAP_NET_ADMIN
// for the veth pair, CAP_NET_RAW for the sockets): skipped with the reason otherwise.
#include <linux/capability.h>
#include <sched.h>
#include <signal.h>
#include <sys/syscall.h>
#include <sys/wait.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <atomic>
#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <thread>

#include "hal/ethercat/check_bus.h"
#include "hal/ethercat/emulator/emulated_bus.h"
#include "hal/ethercat/ethercat_robot.h"
#include "hal/ethercat/raw_socket_link.h"
#include "hal/shm_transport.h"

namespace stride::hal::ethercat {
namespace {

constexpr int kSkipNoNamespace = 77;
constexpr int kSkipNoVeth = 78;

// Runs `body` in a forked child inside a new network namespace with a veth pair
// ecm0 (master) <-> ecs0 (slaves). The child's exit status: 0 pass, 1 fail (reason on
// stderr), 77 / 78 the namespace or the veth pair could not be made.
int RunInPrivateNetwork(const std::function<std::string()>& body) {
  std::fflush(nullptr);
  const pid_t pid = fork();
  if (pid == 0) {
    if (unshare(CLONE_NEWNET) != 0) _exit(kSkipNoNamespace);
    if (std::system("ip link add ecm0 type veth peer name ecs0 && ip link set ecm0 up && ip link set ecs0 up") != 0) {
      _exit(kSkipNoVeth);
    }
    std::string failure;
    try {
      failure = body();
    } catch (const std::exception& e) {
      failure = std::string("exception: ") + e.what();
    }
    if (!failure.empty()) std::fprintf(stderr, "veth test failed: %s\n", failure.c_str());
    std::fflush(nullptr);
    _exit(failure.empty() ? 0 : 1);
  }
  int status = 0;
  waitpid(pid, &status, 0);
  return WIFEXITED(status) ? WEXITSTATUS(status) : 2;
}

#define RUN_OR_SKIP(body)                                                                                            \
  do {                                                                                                               \
    if (geteuid() != 0)                                                                                              \
      GTEST_SKIP() << "needs root: CAP_SYS_ADMIN (unshare -n), CAP_NET_ADMIN "                                       \
                      "(veth pair) and CAP_NET_RAW (AF_PACKET sockets)";                                             \
    const int code = RunInPrivateNetwork(body);                                                                      \
    if (code == kSkipNoNamespace) GTEST_SKIP() << "unshare(CLONE_NEWNET) refused: needs CAP_SYS_ADMIN";              \
    if (code == kSkipNoVeth) GTEST_SKIP() << "`ip link add ... type veth` failed: needs iproute2 and CAP_NET_ADMIN"; \
    EXPECT_EQ(code, 0) << "see the child's message above";                                                           \
  } while (0)

// The emulated bus served on ecs0 by a thread until stopped; on a quiet link it
// still ticks the slaves (their watchdogs run on CLOCK_MONOTONIC).
class ServedBus {
 public:
  ServedBus() : bus_(emulator::EmulatedBus::MakeStrideRobot()), link_("ecs0") {
    for (int j = 0; j < kNumJoints; ++j) bus_->drive(j).set_plant(0.01 * j, -0.02 * j);
    thread_ = std::thread([this] {
      while (!stop_.load()) {
        if (!emulator::ServeOnce(*bus_, link_, MonotonicNowNs() + 5000000)) bus_->Tick();
      }
    });
  }
  ~ServedBus() { Stop(); }
  void Stop() {
    stop_.store(true);
    if (thread_.joinable()) thread_.join();
  }
  emulator::EmulatedBus& bus() { return *bus_; }  // only after Stop()

 private:
  std::unique_ptr<emulator::EmulatedBus> bus_;
  RawSocketLink link_;
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

std::string Check(bool ok, const std::string& what) { return ok ? "" : what; }

// the master on ecm0 in lock-step, brought up to OP (the emulated bus must be served)
std::unique_ptr<EthercatRobot> LockstepRobotOnEcm0() {
  EthercatOptions options;
  options.lockstep = true;
  auto robot =
      std::make_unique<EthercatRobot>(std::make_unique<RawSocketLink>("ecm0"), StrideRobotBusConfig(), options);
  robot->BringUp();
  return robot;
}

TEST(EthercatVeth, BringUpAndCyclicExchangeOverRawSockets) {
  RUN_OR_SKIP([]() -> std::string {
    ServedBus served;
    RawSocketLink probe("ecm0");
    const BusCheck check = CheckBus(probe, StrideRobotBusConfig());
    if (!check.ok) return "check-bus: " + check.report;
    const auto robot = LockstepRobotOnEcm0();
    RobotState state;
    JointCommand command = MakeDampingCommand(1, 0, 2.0);
    command.mode[3] = DriveMode::kPdTorque;
    command.q_des[3] = 0.3;
    command.kp[3] = 40.0;
    int ok = 0;
    constexpr int kCycles = 2000;
    for (int i = 0; i < kCycles; ++i) {
      if (robot->ReadState(state, 0) == HalStatus::kOk && state.drive_status[0] != DriveStatus::kNoData) ++ok;
      robot->WriteCommand(command);
    }
    const EthercatCounters c = robot->ethercat_counters();
    served.Stop();
    std::string failure;
    // a shared 2-core machine may delay a frame beyond the 2 ms timeout now and then
    failure += Check(ok >= kCycles - 20, "only " + std::to_string(ok) + " fresh cycles of " + std::to_string(kCycles));
    failure += Check(c.bus.corrupted_frames == 0 && c.bus.wkc_errors == 0 && c.bus.slave_state_errors == 0,
                     "corrupted / wkc / slave-state errors on a clean link");
    failure += Check(std::abs(state.q[7] - 0.07) < 1e-6 && std::abs(state.qd[7] + 0.14) < 1e-6, "q / qd of joint 7");
    const auto& applied = served.bus().drive(3).applied();
    failure +=
        Check(applied.mode == DriveMode::kPdTorque && applied.kp == 40.0f && std::abs(applied.q_des - 0.3f) < 1e-6f,
              "the PD command did not reach drive 3");
    failure += Check(served.bus().drive(5).applied().mode == DriveMode::kDamping, "drive 5 is not damping");
    return failure;
  });
}

TEST(EthercatVeth, SilentMasterTripsTheDrivesWatchdogInRealTime) {
  RUN_OR_SKIP([]() -> std::string {
    ServedBus served;
    const auto robot = LockstepRobotOnEcm0();
    RobotState state;
    for (int i = 0; i < 10; ++i) robot->ReadState(state, 0);
    usleep(250000);  // the master falls silent for 250 ms (watchdog 100 ms)
    const CycleResult result = robot->master().Exchange();
    const std::uint16_t code = robot->master().status(0).al_status_code;
    served.Stop();
    std::string failure;
    failure += Check(result == CycleResult::kSlaveNotOp, std::string("cycle after silence: ") + ToString(result));
    failure += Check(code == al_code::kSyncManagerWatchdog, "AL status code " + std::to_string(code));
    failure += Check(served.bus().esc(0).counters().watchdog_trips == 1, "watchdog trips of drive 0");
    failure += Check(served.bus().drive(0).status() == DriveStatus::kWatchdogDamping, "drive 0 not watchdog damping");
    return failure;
  });
}

TEST(EthercatVeth, InterfaceGoingDownIsALinkDownError) {
  RUN_OR_SKIP([]() -> std::string {
    ServedBus served;
    const auto robot = LockstepRobotOnEcm0();
    RobotState state;
    for (int i = 0; i < 10; ++i) robot->ReadState(state, 0);
    if (std::system("ip link set ecm0 down") != 0) return "ip link set ecm0 down failed";
    HalStatus last = HalStatus::kOk;
    for (int i = 0; i < 3; ++i) last = robot->ReadState(state, 0);
    const EthercatCounters c = robot->ethercat_counters();
    served.Stop();
    std::string failure;
    failure += Check(last == HalStatus::kError, std::string("third cycle with the link down: ") + ToString(last));
    failure += Check(robot->error_number() == ENETDOWN, "errno " + std::to_string(robot->error_number()));
    failure += Check(c.bus.link_down == 3, "link_down " + std::to_string(c.bus.link_down));
    return failure;
  });
}

// the two executables as an operator uses them: the emulator process on ecs0,
// stride-controller --check-bus on ecm0
TEST(EthercatVeth, ControllerCheckBusAgainstTheEmulatorProcess) {
  RUN_OR_SKIP([]() -> std::string {
    const std::string bin = std::string(STRIDE_BINARY_DIR) + "/bin/";
    const std::string bus = std::string(STRIDE_SOURCE_DIR) + "/config/ethercat/anymal_bus.yaml";
    const std::string wrong = "/tmp/stride_bus_wrong_" + std::to_string(getpid()) + ".yaml";
    // the same bus with another product code for the IMU
    if (std::system(("sed 's/product_code: 0x00001A01/product_code: 0x00001A02/' " + bus + " > " + wrong).c_str()) !=
        0) {
      return "could not write " + wrong;
    }
    const pid_t emulator = fork();
    if (emulator == 0) {
      execl((bin + "stride-ethercat-emulator").c_str(), "stride-ethercat-emulator", "--interface", "ecs0",
            static_cast<char*>(nullptr));
      _exit(127);
    }
    usleep(300000);
    const std::string check = bin + "stride-controller --hal ethercat --interface ecm0 --check-bus --bus-config ";
    const int good = std::system((check + bus + " > /dev/null").c_str());
    const int bad = std::system((check + wrong + " | grep -q 'IDENTITY MISMATCH'").c_str());
    const int bad_exit = std::system((check + wrong + " > /dev/null").c_str());
    kill(emulator, SIGTERM);
    int status = 0;
    waitpid(emulator, &status, 0);
    std::remove(wrong.c_str());
    std::string failure;
    failure += Check(WIFEXITED(good) && WEXITSTATUS(good) == 0, "--check-bus on the matching bus did not exit 0");
    failure += Check(WIFEXITED(bad) && WEXITSTATUS(bad) == 0, "--check-bus did not report the IMU's identity mismatch");
    failure += Check(WIFEXITED(bad_exit) && WEXITSTATUS(bad_exit) == 1, "--check-bus on a mismatch did not exit 1");
    failure += Check(WIFEXITED(status) && WEXITSTATUS(status) == 0, "the emulator did not stop cleanly");
    return failure;
  });
}

TEST(StrideController, EthercatNeedsInterfaceAndBusConfig) {
  const std::string controller = std::string(STRIDE_BINARY_DIR) + "/bin/stride-controller";
  const int missing = std::system((controller + " --hal ethercat --check-bus 2> /dev/null").c_str());
  EXPECT_TRUE(WIFEXITED(missing) && WEXITSTATUS(missing) == 2);
  const std::string bad_config = controller + " --hal ethercat --check-bus --interface lo --bus-config " +
                                 std::string(STRIDE_SOURCE_DIR) + "/config/controller/default.yaml 2>&1";
  FILE* pipe = popen(bad_config.c_str(), "r");
  ASSERT_NE(pipe, nullptr);
  char buffer[4096] = {};
  const std::size_t n = std::fread(buffer, 1, sizeof buffer - 1, pipe);
  const int status = pclose(pipe);
  const std::string text(buffer, n);
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 2) << text;
  EXPECT_NE(text.find("config/controller/default.yaml:"), std::string::npos) << text;
  EXPECT_NE(text.find("missing required list 'slaves'"), std::string::npos) << text;
}

TEST(RawSocketLink, WithoutCapNetRawTheErrorNamesTheCapability) {
  std::fflush(nullptr);
  const pid_t pid = fork();
  if (pid == 0) {
    // drop CAP_NET_RAW from this child (a no-op when it never had it)
    __user_cap_header_struct header{_LINUX_CAPABILITY_VERSION_3, 0};
    __user_cap_data_struct data[2] = {};
    syscall(SYS_capget, &header, data);
    data[0].effective &= ~(1u << CAP_NET_RAW);
    data[0].permitted &= ~(1u << CAP_NET_RAW);
    data[0].inheritable &= ~(1u << CAP_NET_RAW);
    if (syscall(SYS_capset, &header, data) != 0) _exit(3);
    try {
      RawSocketLink link("lo");
    } catch (const LinkError& e) {
      std::fprintf(stderr, "%s\n", e.what());
      _exit(std::string(e.what()).find("CAP_NET_RAW") != std::string::npos ? 0 : 1);
    }
    _exit(2);  // the socket opened without the capability
  }
  int status = 0;
  waitpid(pid, &status, 0);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 0) << "1: message without CAP_NET_RAW, 2: socket opened, 3: capset failed";
}

TEST(RawSocketLink, UnknownInterfaceIsNamed) {
  if (geteuid() != 0) GTEST_SKIP() << "needs CAP_NET_RAW to get past socket()";
  try {
    RawSocketLink link("nosuch9");
    FAIL();
  } catch (const LinkError& e) {
    EXPECT_NE(std::string(e.what()).find("EtherCAT interface 'nosuch9' not found"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace stride::hal::ethercat
