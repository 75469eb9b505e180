// The command server and client over a real Unix socket in a scratch folder: replies,
// the handover to the tick, status, and the socket file's life cycle.
#include "command/command_server.h"

#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/un.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>
#include <fstream>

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
  CommandServer server(path, Settings(), channel);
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
  CommandServer server(path, Settings(), channel);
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

TEST(CommandServer, StatusReportsTheTicksNewestState) {
  const std::string path = testing::SocketPath();
  CommandChannel channel;
  CommandServer server(path, Settings(), channel);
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
                           "velocity=0.300,0.000,0.000", "ramped=0.250,0.000,0.000", "source=timeline",
                           "safety=ok", "torque_clamps=3", "accepted=2", "rejected=1"}) {
    EXPECT_NE(r.text.find(part), std::string::npos) << part << " not in: " << r.text;
  }
  r = SendCommand(path, "help");
  EXPECT_EQ(r.status, Status::kOk);
  EXPECT_NE(r.text.find("walk <gait> [vx vy yaw_rate]"), std::string::npos) << r.text;
}

TEST(CommandServer, OneConnectionCarriesManyCommands) {
  const std::string path = testing::SocketPath();
  CommandChannel channel;
  CommandServer server(path, Settings(), channel);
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
            "velocity <vx> <vy> <yaw_rate> | gait <name> | status | help)\n"
            "ok stand (takes effect after the stand-up)\n");
}

TEST(CommandServer, SocketIsPrivateAndRemovedOnExit) {
  const std::string path = testing::SocketPath();
  CommandChannel channel;
  {
    CommandServer server(path, Settings(), channel);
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
  CommandServer server(path, Settings(), channel);
  server.Start();
  EXPECT_EQ(SendCommand(path, "status").status, Status::kOk);
}

TEST(CommandServer, SocketInUseIsAnErrorAndLeftAlone) {
  const std::string path = testing::SocketPath();
  CommandChannel first_channel, second_channel;
  CommandServer first(path, Settings(), first_channel);
  first.Start();
  try {
    CommandServer second(path, Settings(), second_channel);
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
    CommandServer server(path, Settings(), channel);
    FAIL();
  } catch (const CommandSocketError& e) {
    EXPECT_NE(std::string(e.what()).find("is not a socket"), std::string::npos) << e.what();
  }
  EXPECT_EQ(testing::ReadFile(path), "keep me\n");
  EXPECT_THROW(CommandServer(dir + "/" + std::string(120, 's'), Settings(), channel), CommandSocketError);
  EXPECT_THROW(CommandServer(dir + "/missing_folder/cmd.sock", Settings(), channel), CommandSocketError);
}

}  // namespace
}  // namespace stride::command
