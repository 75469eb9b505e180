// A private network namespace with one veth pair, for `stride run --hal ethercat`:
// stride-controller's master on one end (kMasterInterface), stride-sim's emulated
// slaves on the other (kSlaveInterface), and nothing else: the host's interfaces are
// never touched and runs in parallel each have their own.
//
// The namespace is made by a short-lived child (unshare(CLONE_NEWNET), then iproute2's
// `ip link add ... type veth` inside it) and held by an open file descriptor of it
// (/proc/<child>/ns/net): the processes of the run enter it with setns between fork and
// exec (EnterInChild). When the descriptor is closed and the last process in the
// namespace is gone, the kernel removes the namespace with its veth pair; nothing is
// left behind even when the runner dies.
//
// Needs root: CAP_SYS_ADMIN (unshare, setns), CAP_NET_ADMIN (the veth pair) and, for
// the processes, CAP_NET_RAW (their raw sockets).
#pragma once

#include <stdexcept>
#include <string>

namespace stride::runner {

inline constexpr const char* kMasterInterface = "ecm0";
inline constexpr const char* kSlaveInterface = "ecs0";

class PrivateNetworkError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class PrivateNetwork {
 public:
  // Throws PrivateNetworkError naming what is missing (root, the capability, iproute2)
  // and what `ip` said.
  PrivateNetwork();
  ~PrivateNetwork();
  PrivateNetwork(const PrivateNetwork&) = delete;
  PrivateNetwork& operator=(const PrivateNetwork&) = delete;

  // In a forked child before exec: enters the namespace. Async-signal-safe (one
  // setns(2)); false when it failed.
  bool EnterInChild() const;
  int fd() const { return fd_; }

 private:
  int fd_ = -1;
};

// Why `stride run --hal ethercat` cannot make its network here ("" when it can try):
// not root.
std::string PrivateNetworkUnavailableReason();

}  // namespace stride::runner
