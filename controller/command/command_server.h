// The local operator command interface of stride-controller (--command-socket PATH):
// a Unix-domain stream socket (file mode 0600: the controller's user only), served by
// one non-real-time thread. Protocol: controller/app/command_protocol.h (one command per
// line, one reply line per command; a connection may carry many commands, e.g.
// `socat READLINE UNIX-CONNECT:PATH`; `stride cmd` sends one).
//
// The server thread parses and validates; an accepted stand / walk / velocity / gait
// command is resolved against what the tick follows (the newest status, or the live
// command not yet picked up) and published as an absolute LiveCommand through
// CommandChannel::commands; the tick takes the newest one without waiting. Status
// replies read the tick's newest ControllerStatus. The tick never waits on this thread.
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
  CommandServer(const std::string& path, const CommandLimits& limits, CommandChannel& channel);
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

 private:
  void Serve();
  std::string Reject(const std::string& what);

  std::string path_;
  std::vector<std::string> gaits_;
  std::array<double, 3> limits_{};
  CommandChannel& channel_;
  int listen_fd_ = -1;
  int wake_fd_ = -1;  // eventfd: Stop() wakes the poll
  dev_t socket_dev_ = 0;
  ino_t socket_ino_ = 0;
  std::thread thread_;
  LiveCommand published_;  // the newest command handed to the tick
  std::atomic<std::uint64_t> accepted_{0}, rejected_{0};
};

}  // namespace stride::command
