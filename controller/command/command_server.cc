#include "command/command_server.h"

#include <fcntl.h>
#include <poll.h>
#include <sys/eventfd.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/un.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>

#include "command/command_protocol.h"

namespace stride::command {
namespace {

constexpr std::size_t kMaxClients = 8;

std::string Errno(const char* what) { return std::string(what) + ": " + std::strerror(errno); }

sockaddr_un Address(const std::string& path) {
  sockaddr_un addr{};
  addr.sun_family = AF_UNIX;
  if (path.empty() || path.size() >= sizeof(addr.sun_path)) {
    throw CommandSocketError("command socket '" + path + "': the path must be 1 to " +
                             std::to_string(sizeof(addr.sun_path) - 1) + " bytes long");
  }
  std::memcpy(addr.sun_path, path.c_str(), path.size() + 1);
  return addr;
}

// true when a process accepts connections on the socket at `addr`
bool SomeoneListens(const sockaddr_un& addr) {
  const int fd = socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0);
  if (fd < 0) return false;
  const bool listens = connect(fd, reinterpret_cast<const sockaddr*>(&addr), sizeof(addr)) == 0;
  close(fd);
  return listens;
}

std::string Vector(const std::array<double, 3>& v) {
  char buf[96];
  std::snprintf(buf, sizeof(buf), "%.3f %.3f %.3f", v[0], v[1], v[2]);
  return buf;
}

}  // namespace

CommandServer::CommandServer(const std::string& path, const CommandLimits& limits,
                             CommandChannel& channel)
    : path_(path), gaits_(limits.gaits), limits_(limits.velocity), channel_(channel) {
  const sockaddr_un addr = Address(path);
  struct stat st {};
  if (lstat(path.c_str(), &st) == 0) {
    if (!S_ISSOCK(st.st_mode)) {
      throw CommandSocketError("command socket '" + path + "' exists and is not a socket; not touching it");
    }
    if (SomeoneListens(addr)) {
      throw CommandSocketError("command socket '" + path +
                               "' is in use: another controller listens on it (stop it or choose another path)");
    }
    // left by a controller that did not exit cleanly: nobody listens, remove it
    if (unlink(path.c_str()) != 0 && errno != ENOENT) {
      throw CommandSocketError("command socket '" + path + "' is stale but cannot be removed: " + std::strerror(errno));
    }
  }
  listen_fd_ = socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC | SOCK_NONBLOCK, 0);
  if (listen_fd_ < 0) throw CommandSocketError(Errno("command socket: socket()"));
  if (bind(listen_fd_, reinterpret_cast<const sockaddr*>(&addr), sizeof(addr)) != 0) {
    const std::string why = std::strerror(errno);
    close(listen_fd_);
    throw CommandSocketError("command socket '" + path + "': cannot bind: " + why);
  }
  // owner only; nobody can connect before listen(), so there is no window with wider access
  if (chmod(path.c_str(), 0600) != 0 || listen(listen_fd_, 8) != 0 || lstat(path.c_str(), &st) != 0) {
    const std::string why = std::strerror(errno);
    close(listen_fd_);
    unlink(path.c_str());
    throw CommandSocketError("command socket '" + path + "': " + why);
  }
  socket_dev_ = st.st_dev;
  socket_ino_ = st.st_ino;
  wake_fd_ = eventfd(0, EFD_CLOEXEC | EFD_NONBLOCK);
  if (wake_fd_ < 0) {
    close(listen_fd_);
    unlink(path.c_str());
    throw CommandSocketError(Errno("command socket: eventfd()"));
  }
}

CommandServer::~CommandServer() {
  Stop();
  close(wake_fd_);
  close(listen_fd_);
  // only our own socket: a later controller may have replaced a file someone removed
  struct stat st {};
  if (lstat(path_.c_str(), &st) == 0 && st.st_dev == socket_dev_ && st.st_ino == socket_ino_) {
    unlink(path_.c_str());
  }
}

void CommandServer::Start() {
  if (!thread_.joinable()) thread_ = std::thread([this] { Serve(); });
}

void CommandServer::Stop() {
  if (!thread_.joinable()) return;
  const std::uint64_t one = 1;
  if (write(wake_fd_, &one, sizeof(one)) < 0) std::perror("stride-controller: command server wake");
  thread_.join();
}

std::string CommandServer::Reject(const std::string& what) {
  ++rejected_;
  return "error: " + what;
}

std::string CommandServer::Handle(std::string_view line) {
  const ParseResult parsed = ParseCommand(line, gaits_, limits_);
  if (!parsed.ok) return Reject(parsed.error);
  channel_.status.Acquire();
  const ControllerStatus& status = channel_.status.front();
  const ParsedCommand& c = parsed.command;
  if (c.verb == CommandVerb::kHelp) {
    ++accepted_;
    return "ok " + HelpText();
  }
  if (c.verb == CommandVerb::kStatus) {
    ++accepted_;
    return FormatStatus(status, gaits_, accepted_.load(), rejected_.load());
  }
  if (status.safety_latched) {
    return Reject(std::string("the safety layer latched (") + status.safety_reason +
                  "): the drives are damping and commands are refused until the controller restarts");
  }
  // what the tick follows: our newest command if it has not picked it up yet
  const OperatorRequest& current =
      published_.seq > status.live_seq_applied ? published_.request : status.request;
  const ResolveResult resolved = ResolveCommand(c, current);
  if (!resolved.ok) return Reject(resolved.error);
  published_.seq += 1;
  published_.request = resolved.request;
  channel_.commands.back() = published_;
  channel_.commands.Publish();
  ++accepted_;

  const OperatorRequest& r = resolved.request;
  std::string reply = "ok ";
  switch (c.verb) {
    case CommandVerb::kStand: reply += "stand"; break;
    case CommandVerb::kWalk: reply += "walk " + gaits_[r.gait] + " " + Vector(r.velocity); break;
    case CommandVerb::kVelocity: reply += "velocity " + Vector(r.velocity) + " gait " + gaits_[r.gait]; break;
    case CommandVerb::kGait: reply += "gait " + gaits_[r.gait] + " velocity " + Vector(r.velocity); break;
    default: break;
  }
  if (status.stage != ControllerStage::kLocomotion) reply += " (takes effect after the stand-up)";
  return reply;
}

void CommandServer::Serve() {
  struct Client {
    int fd;
    std::string pending;  // bytes after the last newline
  };
  std::vector<Client> clients;
  std::vector<pollfd> fds;
  char buf[1024];
  auto send_line = [](int fd, const std::string& line) {
    const std::string out = line + "\n";
    return send(fd, out.data(), out.size(), MSG_NOSIGNAL | MSG_DONTWAIT) == static_cast<ssize_t>(out.size());
  };
  while (true) {
    fds.assign({{wake_fd_, POLLIN, 0}, {listen_fd_, POLLIN, 0}});
    for (const auto& c : clients) fds.push_back({c.fd, POLLIN, 0});
    if (poll(fds.data(), fds.size(), -1) < 0) {
      if (errno == EINTR) continue;
      std::perror("stride-controller: command server poll");
      break;
    }
    if (fds[0].revents) break;
    if (fds[1].revents & POLLIN) {
      const int fd = accept4(listen_fd_, nullptr, nullptr, SOCK_CLOEXEC | SOCK_NONBLOCK);
      if (fd >= 0 && clients.size() >= kMaxClients) {
        send_line(fd, "error: too many clients (" + std::to_string(kMaxClients) + " connected)");
        close(fd);
      } else if (fd >= 0) {
        clients.push_back({fd, {}});
      }
    }
    // clients in the order polled (fds[2 + i] is clients[i] before any are removed)
    std::vector<bool> drop(clients.size(), false);
    for (size_t i = 0; i < clients.size() && 2 + i < fds.size(); ++i) {
      if (!fds[2 + i].revents) continue;
      Client& client = clients[i];
      const ssize_t n = recv(client.fd, buf, sizeof(buf), 0);
      if (n < 0 && (errno == EAGAIN || errno == EINTR)) continue;
      if (n <= 0) {
        // end of the connection: a last line without newline still counts
        if (!client.pending.empty()) send_line(client.fd, Handle(client.pending));
        drop[i] = true;
        continue;
      }
      client.pending.append(buf, static_cast<size_t>(n));
      size_t newline;
      while (!drop[i] && (newline = client.pending.find('\n')) != std::string::npos) {
        std::string line = client.pending.substr(0, newline);
        client.pending.erase(0, newline + 1);
        if (!line.empty() && line.back() == '\r') line.pop_back();
        if (!send_line(client.fd, Handle(line))) drop[i] = true;
      }
      if (!drop[i] && client.pending.size() > kMaxCommandBytes) {
        send_line(client.fd, Reject("command longer than " + std::to_string(kMaxCommandBytes) +
                                    " bytes (closing the connection)"));
        drop[i] = true;
      }
    }
    for (size_t i = drop.size(); i-- > 0;) {
      if (!drop[i]) continue;
      close(clients[i].fd);
      clients.erase(clients.begin() + static_cast<std::ptrdiff_t>(i));
    }
  }
  for (const auto& c : clients) close(c.fd);
}

}  // namespace stride::command
