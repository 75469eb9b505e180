#include "command/command_client.h"

#include <poll.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstring>

namespace stride::command {

bool SocketInUse(const std::string& socket_path) {
  sockaddr_un addr{};
  addr.sun_family = AF_UNIX;
  if (socket_path.empty() || socket_path.size() >= sizeof(addr.sun_path)) return false;
  std::memcpy(addr.sun_path, socket_path.c_str(), socket_path.size() + 1);
  const int fd = socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0);
  if (fd < 0) return false;
  const bool listens = connect(fd, reinterpret_cast<const sockaddr*>(&addr), sizeof(addr)) == 0;
  close(fd);
  return listens;
}

CommandReply SendCommand(const std::string& socket_path, const std::string& line, double timeout_s) {
  CommandReply reply;
  sockaddr_un addr{};
  addr.sun_family = AF_UNIX;
  if (socket_path.empty() || socket_path.size() >= sizeof(addr.sun_path)) {
    reply.text = "socket path '" + socket_path + "' is empty or too long";
    return reply;
  }
  if (line.find('\n') != std::string::npos) {
    reply.status = CommandReply::Status::kError;
    reply.text = "error: one command per message (no newline)";
    return reply;
  }
  std::memcpy(addr.sun_path, socket_path.c_str(), socket_path.size() + 1);
  const int fd = socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0);
  if (fd < 0) {
    reply.text = std::string("socket(): ") + std::strerror(errno);
    return reply;
  }
  if (connect(fd, reinterpret_cast<const sockaddr*>(&addr), sizeof(addr)) != 0) {
    const int e = errno;
    close(fd);
    reply.text = "no controller listens on " + socket_path + " (" + std::strerror(e) +
                 "); start one with stride-controller --command-socket " + socket_path +
                 " or stride run <scenario> --command-socket " + socket_path;
    return reply;
  }
  const std::string out = line + "\n";
  if (send(fd, out.data(), out.size(), MSG_NOSIGNAL) != static_cast<ssize_t>(out.size())) {
    const int e = errno;
    close(fd);
    reply.text = "the controller on " + socket_path + " closed the connection (" + std::strerror(e) + ")";
    return reply;
  }
  std::string in;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  char buf[1024];
  while (in.find('\n') == std::string::npos) {
    const auto left =
        std::chrono::duration_cast<std::chrono::milliseconds>(deadline - std::chrono::steady_clock::now());
    pollfd p{fd, POLLIN, 0};
    const int ready = left.count() > 0 ? poll(&p, 1, static_cast<int>(left.count())) : 0;
    if (ready < 0 && errno == EINTR) continue;
    if (ready <= 0) {
      close(fd);
      reply.text = "the controller on " + socket_path + " did not answer within " + std::to_string(timeout_s) + " s";
      return reply;
    }
    const ssize_t n = recv(fd, buf, sizeof(buf), 0);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) break;
    in.append(buf, static_cast<size_t>(n));
  }
  close(fd);
  const size_t newline = in.find('\n');
  if (newline == std::string::npos) {
    reply.text = "the controller on " + socket_path + " closed the connection without a reply";
    return reply;
  }
  reply.text = in.substr(0, newline);
  reply.status = reply.text.rfind("ok", 0) == 0 ? CommandReply::Status::kOk : CommandReply::Status::kError;
  return reply;
}

}  // namespace stride::command
