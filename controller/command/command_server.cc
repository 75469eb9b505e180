#include "command/command_server.h"

#include <fcntl.h>
#include <poll.h>
#include <sys/eventfd.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/un.h>
#include <unistd.h>

#include <time.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>

#include "command/command_protocol.h"

namespace stride::command {
namespace {

constexpr std::size_t kReadChunk = 4096;
constexpr std::size_t kReadPerRound = 4 * kReadChunk;  // per client and poll round: fairness
constexpr std::size_t kMaxBufferedInput = 64 * 1024;   // more stays in the socket (back-pressure)
constexpr std::size_t kMaxDrainBytes = 4 << 20;        // read from a client being closed
constexpr int kAcceptPerRound = 16;

std::int64_t NowNs() {
  timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1000000000 + ts.tv_nsec;
}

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

CommandServer::CommandServer(const std::string& path, const CommandLimits& limits, const ServerConfig& config,
                             CommandChannel& channel)
    : path_(path), gaits_(limits.gaits), limits_(limits.velocity), config_(config), channel_(channel) {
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
  if (chmod(path.c_str(), 0600) != 0 || listen(listen_fd_, 32) != 0 || lstat(path.c_str(), &st) != 0) {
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
    channel_.timing.Acquire();
    return FormatStatus(status, channel_.timing.front(), gaits_, accepted_.load(), rejected_.load());
  }
  if (c.verb == CommandVerb::kRecover) {
    if (!status.safety_latched) return Reject("nothing to recover: the safety layer is not latched");
    if (!status.safety_recoverable) {
      return Reject(std::string("the safety layer latched for '") + status.safety_reason +
                    "', which recover does not end: restart the controller");
    }
    if (status.recover_blocker != nullptr) {
      return Reject(std::string("cannot recover from '") + status.safety_reason + "' yet: " + status.recover_blocker +
                    " (the controller checks again on the next recover)");
    }
  } else if (status.safety_latched) {
    return Reject(
        std::string("the safety layer latched (") + status.safety_reason +
        "): the drives are damping and commands are refused" +
        (status.safety_recoverable ? " until a recover (when the state is sane)" : " until the controller restarts"));
  } else if (status.stage == ControllerStage::kStandingAfterRecovery && c.verb != CommandVerb::kStand) {
    return Reject(
        "the robot stands after a recovery from a latch while walking: walking resumes after a "
        "controller restart");
  }
  // what the tick follows: our newest command if it has not picked it up yet
  const OperatorRequest& current = published_.seq > status.live_seq_applied ? published_.request : status.request;
  const ResolveResult resolved = ResolveCommand(c, current);
  if (!resolved.ok) return Reject(resolved.error);
  published_.seq += 1;
  published_.request = resolved.request;
  published_.recover_requests += c.verb == CommandVerb::kRecover;
  channel_.commands.back() = published_;
  channel_.commands.Publish();
  ++accepted_;

  const OperatorRequest& r = resolved.request;
  std::string reply = "ok ";
  switch (c.verb) {
    case CommandVerb::kStand: reply += "stand"; break;
    case CommandVerb::kRecover:
      return reply + "recover from " + status.safety_reason + ": standing up from the current pose";
    case CommandVerb::kWalk: reply += "walk " + gaits_[r.gait] + " " + Vector(r.velocity); break;
    case CommandVerb::kVelocity: reply += "velocity " + Vector(r.velocity) + " gait " + gaits_[r.gait]; break;
    case CommandVerb::kGait: reply += "gait " + gaits_[r.gait] + " velocity " + Vector(r.velocity); break;
    default: break;
  }
  if (status.stage != ControllerStage::kLocomotion) reply += " (takes effect after the stand-up)";
  return reply;
}

ServerCounters CommandServer::counters() const {
  ServerCounters c;
  c.accepted = accepted_.load();
  c.rejected = rejected_.load();
  c.replies_dropped = replies_dropped_.load();
  c.clients_throttled = clients_throttled_.load();
  c.clients_evicted = clients_evicted_.load();
  c.clients_timed_out = clients_timed_out_.load();
  c.clients_served = clients_served_.load();
  return c;
}

struct CommandServer::Client {
  int fd = -1;
  std::string in;             // received bytes not handled yet (ends with a partial line)
  std::string out;            // replies not sent yet, at most config_.reply_buffer_bytes
  bool skipping = false;      // inside a line longer than kMaxCommandBytes: discarded up to its newline
  bool read_closed = false;   // the client ended its side (or failed): reply, then close
  bool write_closed = false;  // replies can no longer be delivered
  bool throttled = false;     // lines waiting and no tokens left
  double tokens = 0.0;        // lines it may send now (bucket of max_lines_per_s, one second's worth)
  std::int64_t refilled_ns = 0;
  std::int64_t active_ns = 0;          // last byte received or sent, or line carried out
  std::uint64_t unreported_drops = 0;  // replies dropped since the client was last told

  bool done() const { return fd < 0; }
  bool wants_read() const { return !read_closed && !throttled && in.size() < kMaxBufferedInput; }
  bool wants_write() const { return !write_closed && !out.empty(); }
};

void CommandServer::Refill(Client& c, std::int64_t now_ns) const {
  const double dt = static_cast<double>(now_ns - c.refilled_ns) * 1e-9;
  c.tokens = std::min(config_.max_lines_per_s, c.tokens + dt * config_.max_lines_per_s);
  c.refilled_ns = now_ns;
}

// Queues the line saying how many replies were dropped when it fits with `then_bytes`
// more after it.
void CommandServer::NoticeDrops(Client& c, std::size_t then_bytes) {
  if (c.write_closed || c.unreported_drops == 0) return;
  const std::string notice = "error: " + std::to_string(c.unreported_drops) +
                             " replies dropped: the client did not read them (every command was still carried out)";
  if (c.out.size() + notice.size() + 1 + then_bytes > static_cast<std::size_t>(config_.reply_buffer_bytes)) return;
  c.out += notice;
  c.out += '\n';
  c.unreported_drops = 0;
}

void CommandServer::Reply(Client& c, const std::string& line) {
  NoticeDrops(c, line.size() + 1);
  if (c.write_closed || c.unreported_drops > 0 ||
      c.out.size() + line.size() + 1 > static_cast<std::size_t>(config_.reply_buffer_bytes)) {
    ++replies_dropped_;
    ++c.unreported_drops;
    return;
  }
  c.out += line;
  c.out += '\n';
}

// Carries out the complete lines in c.in, in order, while the client has tokens (all of
// them when `unlimited`: a client being closed).
void CommandServer::HandleLines(Client& c, std::int64_t now_ns, bool unlimited) {
  std::size_t pos = 0;
  while (true) {
    const std::size_t newline = c.in.find('\n', pos);
    if (newline == std::string::npos) {
      if (c.in.size() - pos > kMaxCommandBytes) {
        // a line too long: refused once, its bytes up to the next newline discarded
        if (!c.skipping) {
          Reply(c, Reject("command longer than " + std::to_string(kMaxCommandBytes) + " bytes"));
          c.active_ns = now_ns;
        }
        c.skipping = true;
        pos = c.in.size();
      }
      c.throttled = false;
      break;
    }
    if (!unlimited && c.tokens < 1.0) {
      if (!c.throttled) ++clients_throttled_;
      c.throttled = true;
      break;
    }
    std::string_view line(c.in.data() + pos, newline - pos);
    pos = newline + 1;
    if (c.skipping) {  // the end of a line that was too long
      c.skipping = false;
      continue;
    }
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    c.tokens -= 1.0;
    Reply(c, Handle(line));
    c.active_ns = now_ns;
  }
  c.in.erase(0, pos);
}

void CommandServer::Flush(Client& c, std::int64_t now_ns) {
  while (c.wants_write()) {
    const ssize_t n = send(c.fd, c.out.data(), c.out.size(), MSG_NOSIGNAL | MSG_DONTWAIT);
    if (n > 0) {
      c.out.erase(0, static_cast<std::size_t>(n));
      c.active_ns = now_ns;
      if (c.out.empty()) NoticeDrops(c, 0);
      continue;
    }
    if (n < 0 && errno == EINTR) continue;
    if (n < 0 && (errno == EAGAIN || errno == EWOULDBLOCK)) return;
    // the client is gone: what it did not get is dropped (its commands were carried out)
    for (char ch : c.out) replies_dropped_ += ch == '\n';
    c.out.clear();
    c.write_closed = true;
  }
}

void CommandServer::Read(Client& c, std::int64_t now_ns) {
  char buf[kReadChunk];
  std::size_t read = 0;
  while (c.wants_read() && read < kReadPerRound) {
    const ssize_t n = recv(c.fd, buf, sizeof(buf), MSG_DONTWAIT);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0 && (errno == EAGAIN || errno == EWOULDBLOCK)) break;
    if (n <= 0) {
      // end of the connection (or an error): a last line without newline still counts
      c.read_closed = true;
      if (n < 0) c.write_closed = true;
      if (!c.skipping && !c.in.empty()) c.in += '\n';
      break;
    }
    c.in.append(buf, static_cast<std::size_t>(n));
    c.active_ns = now_ns;
    read += static_cast<std::size_t>(n);
    HandleLines(c, now_ns, false);
  }
  HandleLines(c, now_ns, false);
}

// Everything the client had sent is carried out before it is closed (a stand among its
// last lines is never lost); then it is told why (when `why` is not empty).
void CommandServer::Close(Client& c, const std::string& why, std::int64_t now_ns) {
  char buf[kReadChunk];
  std::size_t drained = 0;
  while (!c.read_closed && drained < kMaxDrainBytes) {
    const ssize_t n = recv(c.fd, buf, sizeof(buf), MSG_DONTWAIT);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      if (!c.skipping && !c.in.empty() && !(n < 0 && (errno == EAGAIN || errno == EWOULDBLOCK))) c.in += '\n';
      break;
    }
    c.in.append(buf, static_cast<std::size_t>(n));
    drained += static_cast<std::size_t>(n);
    HandleLines(c, now_ns, true);
  }
  HandleLines(c, now_ns, true);
  if (!why.empty()) Reply(c, "error: closing the connection: " + why);
  Flush(c, now_ns);
  for (char ch : c.out) replies_dropped_ += ch == '\n';
  close(c.fd);
  c.fd = -1;
}

void CommandServer::Accept(std::vector<Client>& clients, std::int64_t now_ns) {
  for (int i = 0; i < kAcceptPerRound; ++i) {
    const int fd = accept4(listen_fd_, nullptr, nullptr, SOCK_CLOEXEC | SOCK_NONBLOCK);
    if (fd < 0) {
      if (errno == EINTR) continue;
      if (errno != EAGAIN && errno != EWOULDBLOCK) std::perror("stride-controller: command server accept");
      return;
    }
    if (clients.size() >= static_cast<std::size_t>(config_.max_clients)) {
      // all slots taken: the longest idle client makes room (a new client is the operator)
      auto oldest = std::min_element(clients.begin(), clients.end(),
                                     [](const Client& a, const Client& b) { return a.active_ns < b.active_ns; });
      Close(
          *oldest,
          "all " + std::to_string(config_.max_clients) + " client slots are taken and this client was idle the longest",
          now_ns);
      ++clients_evicted_;
      clients.erase(oldest);
    }
    Client c;
    c.fd = fd;
    c.tokens = config_.max_lines_per_s;
    c.refilled_ns = now_ns;
    c.active_ns = now_ns;
    clients.push_back(std::move(c));
    ++clients_served_;
  }
}

void CommandServer::Serve() {
  std::vector<Client> clients;
  std::vector<pollfd> fds;
  const auto idle_ns = static_cast<std::int64_t>(config_.idle_timeout_s * 1e9);
  char idle_text[64];
  std::snprintf(idle_text, sizeof(idle_text), "idle for %g s (command_socket.idle_timeout_s)", config_.idle_timeout_s);
  while (true) {
    std::int64_t now = NowNs();
    // timeouts, lines that waited for tokens, and clients that are finished
    for (Client& c : clients) {
      if (now - c.active_ns > idle_ns) {
        Close(c, idle_text, now);
        ++clients_timed_out_;
        continue;
      }
      Refill(c, now);
      if (c.throttled) HandleLines(c, now, false);
      Flush(c, now);
      if (c.read_closed && !c.throttled && (c.out.empty() || c.write_closed)) Close(c, "", now);
    }
    clients.erase(std::remove_if(clients.begin(), clients.end(), [](const Client& c) { return c.done(); }),
                  clients.end());

    fds.assign({{wake_fd_, POLLIN, 0}, {listen_fd_, POLLIN, 0}});
    std::int64_t wait_ns = -1;
    auto wait_at_most = [&wait_ns](std::int64_t ns) { wait_ns = wait_ns < 0 ? ns : std::min(wait_ns, ns); };
    for (const Client& c : clients) {
      const short events = static_cast<short>((c.wants_read() ? POLLIN : 0) | (c.wants_write() ? POLLOUT : 0));
      fds.push_back({events ? c.fd : -1, events, 0});
      wait_at_most(std::max<std::int64_t>(0, c.active_ns + idle_ns - now));
      if (c.throttled) {
        wait_at_most(static_cast<std::int64_t>((1.0 - c.tokens) / config_.max_lines_per_s * 1e9));
      }
    }
    const int timeout_ms = wait_ns < 0 ? -1 : static_cast<int>(std::min<std::int64_t>(wait_ns / 1000000 + 1, 60000));
    if (poll(fds.data(), fds.size(), timeout_ms) < 0) {
      if (errno == EINTR) continue;
      std::perror("stride-controller: command server poll");
      break;
    }
    if (fds[0].revents) break;
    now = NowNs();
    // clients as polled (fds[2 + i] is clients[i]); new ones are appended after them
    const std::size_t polled = clients.size();
    for (std::size_t i = 0; i < polled; ++i) {
      const short revents = fds[2 + i].revents;
      if (!revents) continue;
      Client& c = clients[i];
      if (revents & (POLLHUP | POLLERR | POLLNVAL)) {
        // gone: what it sent is still carried out, then the connection is closed
        Close(c, "", now);
        continue;
      }
      if (revents & POLLIN) Read(c, now);
      Flush(c, now);
    }
    clients.erase(std::remove_if(clients.begin(), clients.end(), [](const Client& c) { return c.done(); }),
                  clients.end());
    if (fds[1].revents & POLLIN) Accept(clients, now);
  }
  for (Client& c : clients) close(c.fd);
}

}  // namespace stride::command
