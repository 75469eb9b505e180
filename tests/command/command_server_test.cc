// The command server and client over a real Unix socket in a scratch folder: replies,
// the handover to the tick, status, and the socket file's life cycle.
#include "command/command_server.h"

#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/un.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <chrono>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <sstream>
#include <thread>

#include "command/command_client.h"
#include "test_support/test_paths.h"

namespace stride::command {
namespace {

using Status = CommandReply::Status;

CommandLimits Settings() { return {{"trot", "static_walk", "pace"}, {0.6, 0.3, 0.6}}; }

// the tick's side: picks up the newest live command and publishes its status
struct FakeTick {
  CommandChannel& channel;
  ControllerStatus status;
  void Tick() {
    if (channel.commands.Acquire()) {
      status.request = channel.commands.front().request;
      status.live_seq_applied = channel.commands.front().seq;
      status.source = CommandSource::kLive;
      ++status.live_commands_applied;
    }
    ++status.ticks;
    channel.status.back() = status;
    channel.status.Publish();
  }
};

// a socket file that nobody listens on (as a killed controller leaves it)
void MakeStaleSocket(const std::string& path) {
  const int fd = socket(AF_UNIX, SOCK_STREAM, 0);
  sockaddr_un addr{};
  addr.sun_family = AF_UNIX;
  std::strcpy(addr.sun_path, path.c_str());
  ASSERT_EQ(bind(fd, reinterpret_cast<sockaddr*>(&addr), sizeof(addr)), 0) << std::strerror(errno);
  close(fd);
}

TEST(CommandServer, CommandsAreRepliedToAndHandedToTheTick) {
  const std::string path = testing::SocketPath();
  CommandChannel channel;
  CommandServer server(path, Settings(), ServerConfig{}, channel);
  server.Start();
  FakeTick tick{channel, {}};

  // before the robot is up: accepted, applied later
  auto r = SendCommand(path, "walk trot 0.3 0 0");
  EXPECT_EQ(r.status, Status::kOk) << r.text;
  EXPECT_EQ(r.text, "ok walk trot 0.300 0.000 0.000 (takes effect after the stand-up)");
  // not picked up yet: velocity changes the pending walk
  r = SendCommand(path, "velocity 0.2 0.1 0");
  EXPECT_EQ(r.text, "ok velocity 0.200 0.100 0.000 gait trot (takes effect after the stand-up)");
  ASSERT_TRUE(channel.commands.Acquire());
  EXPECT_EQ(channel.commands.front().seq, 2u);
  EXPECT_TRUE(channel.commands.front().request.walk);
  EXPECT_EQ(channel.commands.front().request.gait, 0);
  EXPECT_DOUBLE_EQ(channel.commands.front().request.velocity[0], 0.2);
  EXPECT_DOUBLE_EQ(channel.commands.front().request.velocity[1], 0.1);
  // the tick applied it (it re-reads the same slot: Acquire above consumed the fresh flag)
  tick.status.request = channel.commands.front().request;
  tick.status.live_seq_applied = 2;
  tick.status.stage = ControllerStage::kLocomotion;
  tick.Tick();

  r = SendCommand(path, "gait pace");
  EXPECT_EQ(r.text, "ok gait pace velocity 0.200 0.100 0.000");
  tick.Tick();
  EXPECT_EQ(tick.status.request.gait, 2);
  EXPECT_DOUBLE_EQ(tick.status.request.velocity[0], 0.2);

  // a timeline entry took over in the tick: velocity resolves against it
  tick.status.request = {true, 1, {0.1, 0.0, 0.0}};
  tick.status.source = CommandSource::kTimeline;
  tick.Tick();
  r = SendCommand(path, "velocity 0 0 0.4");
  EXPECT_EQ(r.text, "ok velocity 0.000 0.000 0.400 gait static_walk");
  tick.Tick();
  EXPECT_EQ(tick.status.request.gait, 1);

  r = SendCommand(path, "stand");
  EXPECT_EQ(r.text, "ok stand");
  tick.Tick();
  EXPECT_FALSE(tick.status.request.walk);
  EXPECT_EQ(tick.status.live_seq_applied, 5u);
  EXPECT_EQ(server.accepted(), 5u);
  EXPECT_EQ(server.rejected(), 0u);
}

TEST(CommandServer, BadCommandsGetErrorRepliesAndChangeNothing) {
  const std::string path = testing::SocketPath();
  CommandChannel channel;
  CommandServer server(path, Settings(), ServerConfig{}, channel);
  server.Start();
  FakeTick tick{channel, {}};
  tick.status.stage = ControllerStage::kLocomotion;
  tick.Tick();
  struct Case {
    const char* line;
    const char* says;
  };
  for (const Case c : {Case{"fly", "error: unknown command 'fly'"},
                       Case{"walk gallop", "error: unknown gait 'gallop' (known: trot, static_walk, pace)"},
                       Case{"velocity 1 2", "error: 'velocity' takes 3 numbers"},
                       Case{"walk trot nan 0 0", "error: vx = nan is not a finite number"},
                       Case{"walk trot 0.9 0 0", "error: vx = 0.9 m/s is beyond the limit +-0.6 m/s"},
                       Case{"velocity 0.1 0 0", "error: the robot is commanded to stand"},
                       Case{"gait trot", "error: the robot is commanded to stand"}}) {
    const auto r = SendCommand(path, c.line);
    EXPECT_EQ(r.status, Status::kError) << c.line << ": " << r.text;
    EXPECT_EQ(r.text.rfind(c.says, 0), 0u) << c.line << ": " << r.text;
  }
  EXPECT_FALSE(channel.commands.Acquire()) << "a refused command reached the tick";
  EXPECT_EQ(server.rejected(), 7u);
  EXPECT_EQ(server.accepted(), 0u);

  // the safety layer latched: commands are refused, status still answers
  tick.status.safety_latched = true;
  tick.status.safety_reason = "tilt_limit";
  tick.Tick();
  auto r = SendCommand(path, "walk trot 0.1 0 0");
  EXPECT_EQ(r.status, Status::kError);
  EXPECT_NE(r.text.find("safety layer latched (tilt_limit)"), std::string::npos) << r.text;
  r = SendCommand(path, "status");
  EXPECT_EQ(r.status, Status::kOk);
  EXPECT_NE(r.text.find("safety=latched:tilt_limit"), std::string::npos) << r.text;
}

// recover: the one command taken while latched, for a recoverable reason and a sane state
TEST(CommandServer, RecoverIsTakenOnlyWhenTheLatchAllowsIt) {
  const std::string path = testing::SocketPath();
  CommandChannel channel;
  CommandServer server(path, Settings(), ServerConfig{}, channel);
  FakeTick tick{channel, {}};
  tick.status.stage = ControllerStage::kLocomotion;
  tick.Tick();
  std::string r = server.Handle("recover");
  EXPECT_NE(r.find("error: nothing to recover"), std::string::npos) << r;
  tick.status.safety_latched = true;
  tick.status.safety_reason = "non_finite_command";
  tick.status.safety_recoverable = false;
  tick.Tick();
  r = server.Handle("recover");
  EXPECT_NE(r.find("error: the safety layer latched for 'non_finite_command', which recover does not end"),
            std::string::npos)
      << r;
  tick.status.safety_reason = "state_gap";
  tick.status.safety_recoverable = true;
  tick.status.recover_blocker = "a joint moves faster than recovery.max_joint_velocity";
  tick.Tick();
  r = server.Handle("recover");
  EXPECT_NE(r.find("error: cannot recover from 'state_gap' yet: a joint moves faster"), std::string::npos) << r;
  r = server.Handle("walk trot");
  EXPECT_NE(r.find("until a recover"), std::string::npos) << r;
  EXPECT_FALSE(channel.commands.Acquire()) << "a refused command reached the tick";
  tick.status.recover_blocker = nullptr;
  tick.Tick();
  r = server.Handle("recover");
  EXPECT_EQ(r, "ok recover from state_gap: standing up from the current pose");
  ASSERT_TRUE(channel.commands.Acquire());
  EXPECT_EQ(channel.commands.front().recover_requests, 1u);
  EXPECT_FALSE(channel.commands.front().request.walk);
  // a command after it still carries the recover (the tick may not have picked it up)
  tick.status.safety_latched = false;
  tick.Tick();
  EXPECT_EQ(server.Handle("stand").substr(0, 2), "ok");
  ASSERT_TRUE(channel.commands.Acquire());
  EXPECT_EQ(channel.commands.front().recover_requests, 1u);
  // after a recovery from a latch while walking the robot only stands
  tick.status.stage = ControllerStage::kStandingAfterRecovery;
  tick.Tick();
  r = server.Handle("walk trot");
  EXPECT_NE(r.find("walking resumes after a controller restart"), std::string::npos) << r;
  EXPECT_EQ(server.Handle("stand").substr(0, 2), "ok");
}

TEST(CommandServer, StatusReportsTheTicksNewestState) {
  const std::string path = testing::SocketPath();
  CommandChannel channel;
  CommandServer server(path, Settings(), ServerConfig{}, channel);
  server.Start();
  auto r = SendCommand(path, "status");
  EXPECT_EQ(r.status, Status::kOk);
  EXPECT_NE(r.text.find("stage=connecting"), std::string::npos) << r.text;
  FakeTick tick{channel, {}};
  tick.status.stage = ControllerStage::kLocomotion;
  tick.status.t = 12.5;
  tick.status.gait_mode = gait::GaitMode::kWalk;
  tick.status.gait = 0;
  tick.status.request = {true, 0, {0.3, 0, 0}};
  tick.status.velocity_ramped = {0.25, 0, 0};
  tick.status.source = CommandSource::kTimeline;
  tick.status.torque_clamps = 3;
  tick.Tick();
  SendCommand(path, "nonsense");
  r = SendCommand(path, "status");
  EXPECT_EQ(r.status, Status::kOk);
  for (const char* part : {"t=12.500", "ticks=1", "stage=locomotion", "mode=walk", "gait=trot", "command=walk",
                           "velocity=0.300,0.000,0.000", "ramped=0.250,0.000,0.000", "source=timeline", "safety=ok",
                           "torque_clamps=3", "accepted=2", "rejected=1"}) {
    EXPECT_NE(r.text.find(part), std::string::npos) << part << " not in: " << r.text;
  }
  r = SendCommand(path, "help");
  EXPECT_EQ(r.status, Status::kOk);
  EXPECT_NE(r.text.find("walk <gait> [vx vy yaw_rate]"), std::string::npos) << r.text;
}

TEST(CommandServer, OneConnectionCarriesManyCommands) {
  const std::string path = testing::SocketPath();
  CommandChannel channel;
  CommandServer server(path, Settings(), ServerConfig{}, channel);
  server.Start();
  const int fd = socket(AF_UNIX, SOCK_STREAM, 0);
  sockaddr_un addr{};
  addr.sun_family = AF_UNIX;
  std::strcpy(addr.sun_path, path.c_str());
  ASSERT_EQ(connect(fd, reinterpret_cast<sockaddr*>(&addr), sizeof(addr)), 0);
  const std::string lines = "walk trot\r\nbogus\nstand";  // CRLF, and a last line without newline
  ASSERT_EQ(send(fd, lines.data(), lines.size(), 0), static_cast<ssize_t>(lines.size()));
  shutdown(fd, SHUT_WR);
  std::string in;
  char buf[512];
  for (ssize_t n; (n = recv(fd, buf, sizeof(buf), 0)) > 0;) in.append(buf, n);
  close(fd);
  EXPECT_EQ(in,
            "ok walk trot 0.000 0.000 0.000 (takes effect after the stand-up)\n"
            "error: unknown command 'bogus' (commands: stand | walk <gait> [vx vy yaw_rate] | "
            "velocity <vx> <vy> <yaw_rate> | gait <name> | recover | status | help)\n"
            "ok stand (takes effect after the stand-up)\n");
}

TEST(CommandServer, SocketIsPrivateAndRemovedOnExit) {
  const std::string path = testing::SocketPath();
  CommandChannel channel;
  {
    CommandServer server(path, Settings(), ServerConfig{}, channel);
    server.Start();
    struct stat st {};
    ASSERT_EQ(lstat(path.c_str(), &st), 0);
    EXPECT_TRUE(S_ISSOCK(st.st_mode));
    EXPECT_EQ(st.st_mode & 0777, 0600u);
  }
  EXPECT_FALSE(std::filesystem::exists(path));
  const auto r = SendCommand(path, "status");
  EXPECT_EQ(r.status, Status::kNoController);
  EXPECT_NE(r.text.find("no controller listens on " + path), std::string::npos) << r.text;
}

TEST(CommandServer, StaleSocketIsReplaced) {
  const std::string path = testing::SocketPath();
  MakeStaleSocket(path);
  ASSERT_TRUE(std::filesystem::exists(path));
  EXPECT_EQ(SendCommand(path, "status").status, Status::kNoController);
  CommandChannel channel;
  CommandServer server(path, Settings(), ServerConfig{}, channel);
  server.Start();
  EXPECT_EQ(SendCommand(path, "status").status, Status::kOk);
}

TEST(CommandServer, SocketInUseIsAnErrorAndLeftAlone) {
  const std::string path = testing::SocketPath();
  CommandChannel first_channel, second_channel;
  CommandServer first(path, Settings(), ServerConfig{}, first_channel);
  first.Start();
  try {
    CommandServer second(path, Settings(), ServerConfig{}, second_channel);
    FAIL() << "a second server took a socket in use";
  } catch (const CommandSocketError& e) {
    EXPECT_NE(std::string(e.what()).find("'" + path + "' is in use"), std::string::npos) << e.what();
  }
  // the first server still serves on its (unremoved) socket
  EXPECT_EQ(SendCommand(path, "stand").status, Status::kOk);
  EXPECT_EQ(first.accepted(), 1u);
}

TEST(CommandServer, SomethingElseAtThePathIsNotRemoved) {
  const std::string dir = testing::ScratchDir();
  const std::string path = dir + "/notes.txt";
  std::ofstream(path) << "keep me\n";
  CommandChannel channel;
  try {
    CommandServer server(path, Settings(), ServerConfig{}, channel);
    FAIL();
  } catch (const CommandSocketError& e) {
    EXPECT_NE(std::string(e.what()).find("is not a socket"), std::string::npos) << e.what();
  }
  EXPECT_EQ(testing::ReadFile(path), "keep me\n");
  EXPECT_THROW(CommandServer(dir + "/" + std::string(120, 's'), Settings(), ServerConfig{}, channel),
               CommandSocketError);
  EXPECT_THROW(CommandServer(dir + "/missing_folder/cmd.sock", Settings(), ServerConfig{}, channel),
               CommandSocketError);
}

// A stop is never lost (issue 10, defect 4): floods, clients that do not read, idle
// clients that hold every slot.

using Clock = std::chrono::steady_clock;

int Connect(const std::string& path) {
  const int fd = socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0);
  sockaddr_un addr{};
  addr.sun_family = AF_UNIX;
  std::strcpy(addr.sun_path, path.c_str());
  EXPECT_EQ(connect(fd, reinterpret_cast<sockaddr*>(&addr), sizeof(addr)), 0) << std::strerror(errno);
  return fd;
}

// everything the server sends until it closes the connection (or `timeout_s`)
std::string ReadToEnd(int fd, double timeout_s = 10.0) {
  timeval tv{static_cast<time_t>(timeout_s), static_cast<suseconds_t>((timeout_s - static_cast<int>(timeout_s)) * 1e6)};
  setsockopt(fd, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof(tv));
  std::string in;
  char buf[4096];
  for (ssize_t n; (n = recv(fd, buf, sizeof(buf), 0)) > 0;) in.append(buf, static_cast<size_t>(n));
  return in;
}

std::vector<std::string> Lines(const std::string& text) {
  std::vector<std::string> lines;
  std::stringstream in(text);
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  return lines;
}

// blocking send of all of `text` (the kernel's buffers fill: this waits for the server)
void SendAll(int fd, const std::string& text) {
  size_t sent = 0;
  while (sent < text.size()) {
    const ssize_t n = send(fd, text.data() + sent, text.size() - sent, MSG_NOSIGNAL);
    ASSERT_GT(n, 0) << std::strerror(errno);
    sent += static_cast<size_t>(n);
  }
}

bool WaitUntil(const std::function<bool()>& done, double timeout_s) {
  const auto end = Clock::now() + std::chrono::duration<double>(timeout_s);
  while (Clock::now() < end) {
    if (done()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  return done();
}

// thousands of pipelined walk / velocity lines and a final stand, from a client that
// never reads a reply: every line is carried out in order (the robot's request ends as
// stand), the replies that did not fit are dropped and counted, and the client is told
// how many
TEST(CommandServerFlood, PipelinedLinesEndingInStandAreAllCarriedOut) {
  const std::string path = testing::SocketPath();
  CommandChannel channel;
  ServerConfig config;
  config.reply_buffer_bytes = 4096;
  config.max_lines_per_s = 1e6;  // the flood itself, not the throttle (next test)
  CommandServer server(path, Settings(), config, channel);
  server.Start();
  FakeTick tick{channel, {}};
  tick.status.stage = ControllerStage::kLocomotion;
  tick.Tick();
  constexpr int kLines = 20000;
  std::string flood = "walk trot 0.1 0 0\n";
  for (int i = 1; i < kLines - 1; ++i) flood += "velocity 0." + std::to_string(i % 5 + 1) + " 0 0\n";
  flood += "stand\n";
  const int fd = Connect(path);
  std::thread writer([&] {
    SendAll(fd, flood);
    shutdown(fd, SHUT_WR);
  });
  const bool all = WaitUntil([&] { return server.accepted() == kLines; }, 30.0);
  writer.join();
  EXPECT_TRUE(all) << server.accepted() << " of " << kLines << " lines carried out";
  tick.Tick();
  EXPECT_FALSE(tick.status.request.walk) << "the final stand was lost";
  EXPECT_EQ(server.rejected(), 0u);
  const ServerCounters counters = server.counters();
  EXPECT_GT(counters.replies_dropped, 0u);

  // what the client gets when it reads at last: replies in order, then one line with the
  // number dropped; every line is answered or counted there
  const std::vector<std::string> replies = Lines(ReadToEnd(fd));
  close(fd);
  ASSERT_FALSE(replies.empty());
  EXPECT_EQ(replies.front(), "ok walk trot 0.100 0.000 0.000");
  std::uint64_t ok = 0, dropped = 0;
  for (const auto& r : replies) {
    if (r.rfind("ok ", 0) == 0) {
      ++ok;
    } else {
      unsigned long long n = 0;
      ASSERT_EQ(std::sscanf(r.c_str(), "error: %llu replies dropped: the client did not read them", &n), 1) << r;
      dropped += n;
    }
  }
  EXPECT_EQ(ok + dropped, static_cast<std::uint64_t>(kLines));
  EXPECT_EQ(dropped, counters.replies_dropped);
}

// a client faster than max_lines_per_s is read more slowly, loses nothing, and does
// not starve another client
TEST(CommandServerFlood, AFastClientIsThrottledNotDroppedAndOthersAreStillServed) {
  const std::string path = testing::SocketPath();
  CommandChannel channel;
  ServerConfig config;
  config.max_lines_per_s = 1000;
  CommandServer server(path, Settings(), config, channel);
  server.Start();
  FakeTick tick{channel, {}};
  tick.status.stage = ControllerStage::kLocomotion;
  tick.Tick();
  constexpr int kLines = 3000;
  std::string flood;
  for (int i = 0; i < kLines - 1; ++i) flood += "walk trot 0.2 0 0\n";
  flood += "stand\n";
  const int fd = Connect(path);
  const auto start = Clock::now();
  std::thread writer([&] { SendAll(fd, flood); });
  // meanwhile the operator's commands are answered at once
  ASSERT_TRUE(WaitUntil([&] { return server.counters().clients_throttled > 0; }, 5.0));
  const auto asked = Clock::now();
  const CommandReply status = SendCommand(path, "status", 2.0);
  EXPECT_EQ(status.status, Status::kOk) << status.text;
  EXPECT_LT(std::chrono::duration<double>(Clock::now() - asked).count(), 1.0);  // not after the flood's 2 s
  const bool all = WaitUntil([&] { return server.accepted() == kLines + 1; }, 30.0);
  const double took = std::chrono::duration<double>(Clock::now() - start).count();
  writer.join();
  close(fd);
  EXPECT_TRUE(all) << server.accepted();
  // 1000 lines at once (the bucket), the other 2000 at 1000 per second
  EXPECT_GT(took, 1.5);
  tick.Tick();
  EXPECT_FALSE(tick.status.request.walk);
  EXPECT_GE(server.counters().clients_throttled, 1u);
}

// a throttled client closed by the server (here: evicted for a new client) has every
// line it sent carried out first: its stand is not lost
TEST(CommandServerFlood, AClosedClientsPendingStandIsStillCarriedOut) {
  const std::string path = testing::SocketPath();
  CommandChannel channel;
  ServerConfig config;
  config.max_clients = 1;
  config.max_lines_per_s = 10;
  CommandServer server(path, Settings(), config, channel);
  server.Start();
  FakeTick tick{channel, {}};
  tick.status.stage = ControllerStage::kLocomotion;
  tick.Tick();
  std::string lines;
  for (int i = 0; i < 200; ++i) lines += "walk trot 0.2 0 0\n";
  lines += "stand\n";
  const int flooder = Connect(path);
  SendAll(flooder, lines);
  ASSERT_TRUE(WaitUntil([&] { return server.counters().clients_throttled > 0; }, 5.0));
  EXPECT_LT(server.accepted(), 201u);
  // the operator takes the only slot
  const CommandReply r = SendCommand(path, "status", 2.0);
  EXPECT_EQ(r.status, Status::kOk) << r.text;
  EXPECT_EQ(server.accepted(), 202u);  // 201 of the flooder, then the operator's status
  tick.Tick();
  EXPECT_FALSE(tick.status.request.walk);
  EXPECT_EQ(server.counters().clients_evicted, 1u);
  const std::string end = ReadToEnd(flooder, 2.0);
  close(flooder);
  EXPECT_NE(end.find("error: closing the connection: all 1 client slots are taken"), std::string::npos) << end;
}

// eight idle clients hold every slot; the operator's stand still gets through, and the
// longest idle client is told why it was closed
TEST(CommandServerSlots, EightIdleClientsThenTheOperatorsStandSucceeds) {
  const std::string path = testing::SocketPath();
  CommandChannel channel;
  CommandServer server(path, Settings(), ServerConfig{}, channel);
  server.Start();
  std::vector<int> idle;
  for (int i = 0; i < 8; ++i) {
    idle.push_back(Connect(path));
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  ASSERT_TRUE(WaitUntil([&] { return server.counters().clients_served == 8; }, 2.0));
  const CommandReply r = SendCommand(path, "stand", 2.0);
  EXPECT_EQ(r.status, Status::kOk) << r.text;
  EXPECT_EQ(r.text, "ok stand (takes effect after the stand-up)");
  ASSERT_TRUE(channel.commands.Acquire());
  EXPECT_FALSE(channel.commands.front().request.walk);
  EXPECT_EQ(server.counters().clients_evicted, 1u);
  EXPECT_EQ(ReadToEnd(idle[0], 2.0),
            "error: closing the connection: all 8 client slots are taken and this client was idle the longest\n");
  // the other seven are still served
  SendAll(idle[7], "status\n");
  shutdown(idle[7], SHUT_WR);
  const std::string reply = ReadToEnd(idle[7], 2.0);
  EXPECT_EQ(reply.rfind("ok status", 0), 0u) << reply;
  for (int fd : idle) close(fd);
}

TEST(CommandServerSlots, IdleClientsTimeOutAndActiveOnesStay) {
  const std::string path = testing::SocketPath();
  CommandChannel channel;
  ServerConfig config;
  config.idle_timeout_s = 0.5;
  CommandServer server(path, Settings(), config, channel);
  server.Start();
  const int idle = Connect(path), active = Connect(path);
  std::string answers;
  char buf[1024];
  for (int i = 0; i < 10; ++i) {  // 1 s, a command every 0.1 s
    SendAll(active, "help\n");
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    const ssize_t n = recv(active, buf, sizeof(buf), MSG_DONTWAIT);
    if (n > 0) answers.append(buf, static_cast<size_t>(n));
  }
  EXPECT_EQ(ReadToEnd(idle, 2.0), "error: closing the connection: idle for 0.5 s (command_socket.idle_timeout_s)\n");
  EXPECT_EQ(server.counters().clients_timed_out, 1u);
  // the active one was answered every time and still works, then idles out too
  SendAll(active, "status\n");
  answers += ReadToEnd(active, 3.0);
  const std::vector<std::string> lines = Lines(answers);
  ASSERT_EQ(lines.size(), 12u) << answers;
  EXPECT_EQ(lines[9].rfind("ok commands:", 0), 0u) << lines[9];
  EXPECT_EQ(lines[10].rfind("ok status", 0), 0u) << lines[10];
  EXPECT_NE(lines[11].find("idle for 0.5 s"), std::string::npos) << lines[11];
  close(idle);
  close(active);
}

// a client that reads its replies late gets the first ones in order and a count of the
// rest; every command it sent was carried out, in order
TEST(CommandServerSlots, ASlowReaderLosesRepliesNeverCommands) {
  const std::string path = testing::SocketPath();
  CommandChannel channel;
  ServerConfig config;
  config.reply_buffer_bytes = 2048;
  config.max_lines_per_s = 1e6;
  CommandServer server(path, Settings(), config, channel);
  server.Start();
  FakeTick tick{channel, {}};
  tick.status.stage = ControllerStage::kLocomotion;
  tick.Tick();
  constexpr int kStatus = 3000;
  std::string lines = "walk trot 0.1 0 0\n";
  for (int i = 0; i < kStatus; ++i) lines += "status\n";
  lines += "velocity 0.25 0 0\n";
  const int fd = Connect(path);
  std::thread writer([&] {
    SendAll(fd, lines);
    shutdown(fd, SHUT_WR);
  });
  ASSERT_TRUE(WaitUntil([&] { return server.accepted() == kStatus + 2; }, 20.0)) << server.accepted();
  writer.join();
  std::this_thread::sleep_for(std::chrono::milliseconds(300));  // the slow reader
  const std::vector<std::string> replies = Lines(ReadToEnd(fd));
  close(fd);
  tick.Tick();
  EXPECT_TRUE(tick.status.request.walk);
  EXPECT_DOUBLE_EQ(tick.status.request.velocity[0], 0.25);  // the last line, after all the others
  ASSERT_GE(replies.size(), 3u);
  EXPECT_EQ(replies[0], "ok walk trot 0.100 0.000 0.000");
  EXPECT_EQ(replies[1].rfind("ok status", 0), 0u);
  std::uint64_t answered = 0, counted = 0;
  for (const auto& r : replies) {
    unsigned long long n = 0;
    if (std::sscanf(r.c_str(), "error: %llu replies dropped", &n) == 1) {
      counted += n;
    } else {
      ++answered;
    }
  }
  EXPECT_EQ(answered + counted, static_cast<std::uint64_t>(kStatus + 2));
  EXPECT_GT(counted, 0u);
  EXPECT_EQ(server.counters().replies_dropped, counted);
}

// a line longer than the limit is refused; the lines after it are still carried out
TEST(CommandServerSlots, AnOverlongLineDoesNotCostTheLinesAfterIt) {
  const std::string path = testing::SocketPath();
  CommandChannel channel;
  CommandServer server(path, Settings(), ServerConfig{}, channel);
  server.Start();
  const int fd = Connect(path);
  SendAll(fd, std::string(300, 'x'));  // no newline yet
  ASSERT_TRUE(WaitUntil([&] { return server.rejected() == 1; }, 2.0));
  SendAll(fd, std::string(100, 'y') + "\nstand\n");
  shutdown(fd, SHUT_WR);
  EXPECT_EQ(ReadToEnd(fd), "error: command longer than 256 bytes\nok stand (takes effect after the stand-up)\n");
  close(fd);
  EXPECT_EQ(server.accepted(), 1u);
}

}  // namespace
}  // namespace stride::command
