// Client side of the local command interface (controller/app/command_server.h): sends
// one command line and waits for its reply line. Used by `stride cmd` and the tests.
// Plain POSIX, no dependency on the controller.
#pragma once

#include <string>

namespace stride::command {

struct CommandReply {
  enum class Status {
    kOk,            // the controller accepted the command: "ok ..."
    kError,         // the controller refused it: "error: ..."
    kNoController,  // nobody listens on the socket (or it did not answer in time)
  };
  Status status = Status::kNoController;
  std::string text;  // the reply line (no newline), or what went wrong connecting
};

// True when a process accepts connections on the socket at `path` (a controller, or
// anything else: the path is taken).
bool SocketInUse(const std::string& socket_path);

// `line` must not contain a newline. Waits up to timeout_s [s wall] for the reply.
CommandReply SendCommand(const std::string& socket_path, const std::string& line, double timeout_s = 3.0);

}  // namespace stride::command
