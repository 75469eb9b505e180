// The local operator command interface of stride-controller (--command-socket PATH):
// a Unix-domain stream socket (file mode 0600: the controller's user only), served by
// one non-real-time thread. Protocol: controller/app/command_protocol.h (one command per
// line, one reply line per command; a connection may carry many commands, e.g.
// `socat READLINE UNIX-CONNECT:PATH`; `stride cmd` sends one).
//
// The server thread parses and validates; an accepted stand / walk / velocity / gait
// command is resolved against what the tick follows (the newest status, or the live
// command not yet picked up) and published as an absolute LiveCommand through
// CommandChannel::commands before its reply is written; the tick takes the newest one
// without waiting (a stand is in effect at the next tick). Status replies read the
// tick's newest ControllerStatus and the loop's newest TickTimingStatus. The tick never
// waits on this thread.
//
// A stop is never lost (ServerConfig, README "Driving the robot by hand"):
// - every line a client sent is carried out in order, whether or not it reads its
//   replies: replies wait in a bounded buffer per client and beyond it are dropped
//   (counted; the client gets one line saying how many), commands never are;
// - a client that sends faster than max_lines_per_s is read more slowly (back-pressure:
//   its writes block, nothing it sent is discarded), so it cannot starve the others;
// - a client closed by the server (idle timeout, or evicted because all max_clients
//   slots are taken and it was idle the longest) has everything it had sent carried
//   out first, then gets a line saying why;
// - there is always a slot for a new client (the operator): the longest idle one goes.
#pragma once

#include <sys/types.h>

#include <atomic>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <string_view>
#include <thread>
#include <vector>

#include "command/command_types.h"

namespace stride::command {

// The socket cannot be served (in use by a running controller, path not a socket,
// too long, bind failed). The message names the path and what to do.
class CommandSocketError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class CommandServer {
 public:
  // Binds and listens on `path`. A socket file that nobody listens on (left by a
  // controller that was killed) is removed first; anything else at `path` is left alone
  // and is an error. Throws CommandSocketError.
  CommandServer(const std::string& path, const CommandLimits& limits, const ServerConfig& config,
                CommandChannel& channel);
  // Stops the thread and removes the socket file (if it is still the one it created).
  ~CommandServer();
  CommandServer(const CommandServer&) = delete;
  CommandServer& operator=(const CommandServer&) = delete;

  void Start();  // serve in a thread
  void Stop();   // idempotent

  // One command line -> one reply line (no newline). Server thread only (or before Start).
  std::string Handle(std::string_view line);

  const std::string& path() const { return path_; }
  std::uint64_t accepted() const { return accepted_.load(); }
  std::uint64_t rejected() const { return rejected_.load(); }
  ServerCounters counters() const;  // any thread

 private:
  struct Client;
  void Serve();
  std::string Reject(const std::string& what);
  void Accept(std::vector<Client>& clients, std::int64_t now_ns);
  void Read(Client& client, std::int64_t now_ns);
  void HandleLines(Client& client, std::int64_t now_ns, bool unlimited);
  void Reply(Client& client, const std::string& line);
  void NoticeDrops(Client& client, std::size_t then_bytes);
  void Flush(Client& client, std::int64_t now_ns);
  void Close(Client& client, const std::string& why, std::int64_t now_ns);
  void Refill(Client& client, std::int64_t now_ns) const;

  std::string path_;
  std::vector<std::string> gaits_;
  std::array<double, 3> limits_{};
  ServerConfig config_;
  CommandChannel& channel_;
  int listen_fd_ = -1;
  int wake_fd_ = -1;  // eventfd: Stop() wakes the poll
  dev_t socket_dev_ = 0;
  ino_t socket_ino_ = 0;
  std::thread thread_;
  LiveCommand published_;  // the newest command handed to the tick
  std::atomic<std::uint64_t> accepted_{0}, rejected_{0};
  std::atomic<std::uint64_t> replies_dropped_{0}, clients_throttled_{0}, clients_evicted_{0}, clients_timed_out_{0},
      clients_served_{0};
};

}  // namespace stride::command
