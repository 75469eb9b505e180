#include "tools/runner/private_network.h"

#include <fcntl.h>
#include <poll.h>
#include <sched.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstring>

namespace stride::runner {
namespace {

constexpr int kExitUnshareRefused = 77;
constexpr int kSetupTimeoutMs = 10000;

// reads the child's output until it says "ready" or closes it
std::string ReadUntilReady(int fd, bool& ready) {
  std::string text;
  ready = false;
  const auto start = std::chrono::steady_clock::now();
  while (true) {
    const auto waited =
        std::chrono::duration_cast<std::chrono::milliseconds>(std::chrono::steady_clock::now() - start).count();
    if (waited > kSetupTimeoutMs) {
      text += "(no answer within 10 s)";
      return text;
    }
    pollfd p{fd, POLLIN, 0};
    if (poll(&p, 1, static_cast<int>(kSetupTimeoutMs - waited)) < 0 && errno != EINTR) return text;
    char buffer[512];
    const ssize_t n = read(fd, buffer, sizeof buffer);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return text;
    text.append(buffer, static_cast<std::size_t>(n));
    if (text.find("ready\n") != std::string::npos) {
      ready = true;
      return text;
    }
  }
}

}  // namespace

std::string PrivateNetworkUnavailableReason() {
  if (geteuid() != 0) {
    return "needs root: CAP_SYS_ADMIN (a private network namespace), CAP_NET_ADMIN (its veth pair) and "
           "CAP_NET_RAW (the raw sockets of the EtherCAT master and the emulated slaves)";
  }
  return "";
}

PrivateNetwork::PrivateNetwork() {
  if (const std::string why = PrivateNetworkUnavailableReason(); !why.empty()) {
    throw PrivateNetworkError("--hal ethercat " + why);
  }
  int out[2], hold[2];
  if (pipe2(out, O_CLOEXEC) != 0) throw PrivateNetworkError(std::string("pipe: ") + std::strerror(errno));
  if (pipe2(hold, O_CLOEXEC) != 0) {
    close(out[0]);
    close(out[1]);
    throw PrivateNetworkError(std::string("pipe: ") + std::strerror(errno));
  }
  const std::string m = kMasterInterface, s = kSlaveInterface;
  const std::string script = "PATH=/usr/sbin:/sbin:/usr/bin:/bin:$PATH; ip link add " + m + " type veth peer name " +
                             s + " && ip link set " + m + " up && ip link set " + s +
                             " up && echo ready && exec cat > /dev/null";
  const pid_t pid = fork();
  if (pid < 0) throw PrivateNetworkError(std::string("fork: ") + std::strerror(errno));
  if (pid == 0) {
    // only async-signal-safe calls until exec (stride batch has threads)
    if (unshare(CLONE_NEWNET) != 0) _exit(kExitUnshareRefused);
    dup2(hold[0], STDIN_FILENO);
    dup2(out[1], STDOUT_FILENO);
    dup2(out[1], STDERR_FILENO);
    execl("/bin/sh", "sh", "-c", script.c_str(), static_cast<char*>(nullptr));
    _exit(127);
  }
  close(out[1]);
  close(hold[0]);
  bool ready = false;
  const std::string said = ReadUntilReady(out[0], ready);
  if (ready) fd_ = open(("/proc/" + std::to_string(pid) + "/ns/net").c_str(), O_RDONLY | O_CLOEXEC);
  const int open_errno = errno;
  close(hold[1]);  // the child's `cat` ends, and with it the child
  close(out[0]);
  if (!ready) kill(pid, SIGKILL);  // a set-up that hangs is not waited for
  int status = 0;
  waitpid(pid, &status, 0);
  if (ready && fd_ >= 0) return;
  if (ready) {
    throw PrivateNetworkError(std::string("cannot hold the private network namespace: /proc/<pid>/ns/net: ") +
                              std::strerror(open_errno));
  }
  if (WIFEXITED(status) && WEXITSTATUS(status) == kExitUnshareRefused) {
    throw PrivateNetworkError(
        "--hal ethercat: unshare(CLONE_NEWNET) was refused: a private network namespace "
        "needs CAP_SYS_ADMIN");
  }
  std::string text = said;
  while (!text.empty() && (text.back() == '\n' || text.back() == ' ')) text.pop_back();
  throw PrivateNetworkError("--hal ethercat: could not make the veth pair " + m + " <-> " + s +
                            " in a private network namespace (needs iproute2 and CAP_NET_ADMIN): " +
                            (text.empty() ? "the set-up shell failed" : text));
}

PrivateNetwork::~PrivateNetwork() {
  if (fd_ >= 0) close(fd_);
}

bool PrivateNetwork::EnterInChild() const { return setns(fd_, CLONE_NEWNET) == 0; }

}  // namespace stride::runner
