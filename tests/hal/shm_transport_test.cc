#include "hal/shm_transport.h"

#include <fcntl.h>
#include <gtest/gtest.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <regex>
#include <thread>
#include <vector>

#include "hal/robot_interface.h"
#include "hal/shm_event.h"

namespace stride::hal {
namespace {

std::string UniqueName(const char* tag) {
  static int n = 0;
  return "/stride-test-" + std::string(tag) + "-" + std::to_string(getpid()) + "-" + std::to_string(++n);
}

TEST(ShmTransport, StateAndCommandRoundTrip) {
  const std::string name = UniqueName("rt");
  auto server = ShmServer::Create(name, SyncMode::kLockstep);
  auto client = ShmClient::Open(name, 1.0);
  EXPECT_TRUE(server->client_attached());
  EXPECT_EQ(client->mode(), SyncMode::kLockstep);

  RobotState state;
  state.sequence = 7;
  state.stamp_ns = 123456789;
  state.q[4] = 0.25;
  state.truth.valid = 1;
  state.truth.p_world_base = {1, 2, 3};
  server->PublishState(state);
  RobotState got;
  ASSERT_EQ(client->WaitForState(100000000, got), WaitResult::kReady);
  EXPECT_EQ(got.sequence, 7u);
  EXPECT_EQ(got.stamp_ns, 123456789);
  EXPECT_DOUBLE_EQ(got.q[4], 0.25);
  EXPECT_DOUBLE_EQ(got.truth.p_world_base[2], 3.0);
  // no newer state: times out instead of returning the old one again
  EXPECT_EQ(client->WaitForState(20000000, got), WaitResult::kTimeout);

  JointCommand command = MakeDampingCommand(5, 7, 2.0);
  command.tau_ff[11] = -12.5;
  client->SendCommand(command);
  JointCommand received;
  ASSERT_EQ(server->WaitForCommand(100000000, received), WaitResult::kReady);
  EXPECT_EQ(received.sequence, 5u);
  EXPECT_EQ(received.state_sequence, 7u);
  EXPECT_DOUBLE_EQ(received.tau_ff[11], -12.5);
  EXPECT_EQ(received.mode[0], DriveMode::kDamping);
  EXPECT_EQ(server->WaitForCommand(20000000, received), WaitResult::kTimeout);
}

TEST(ShmTransport, LockstepPingPongAcrossThreads) {
  const std::string name = UniqueName("pp");
  auto server = ShmServer::Create(name, SyncMode::kLockstep);
  std::thread controller([&] {
    auto client = ShmClient::Open(name, 1.0);
    RobotState s;
    while (client->WaitForState(1000000000, s) == WaitResult::kReady) {
      JointCommand c;
      c.sequence = s.sequence;
      c.state_sequence = s.sequence;
      c.q_des[0] = s.q[0] * 2.0;
      client->SendCommand(c);
    }
  });
  for (std::uint64_t k = 1; k <= 500; ++k) {
    RobotState s;
    s.sequence = k;
    s.q[0] = static_cast<double>(k);
    server->PublishState(s);
    JointCommand c;
    ASSERT_EQ(server->WaitForCommand(1000000000, c), WaitResult::kReady);
    ASSERT_EQ(c.state_sequence, k);
    ASSERT_DOUBLE_EQ(c.q_des[0], 2.0 * k);
  }
  server->SignalShutdown();
  controller.join();
}

TEST(ShmTransport, ShutdownWakesTheClient) {
  const std::string name = UniqueName("sd");
  auto server = ShmServer::Create(name, SyncMode::kRealtime);
  auto client = ShmClient::Open(name, 1.0);
  server->SignalShutdown();
  RobotState s;
  EXPECT_EQ(client->WaitForState(1000000000, s), WaitResult::kShutdown);
}

TEST(ShmTransport, VersionMismatchIsRefusedWithBothVersions) {
  const std::string name = UniqueName("ver");
  CreateShmWithVersionForTest(name, kShmLayoutVersion + 41);
  try {
    ShmClient::Open(name, 0.5);
    FAIL() << "a mismatched layout must be refused";
  } catch (const HalError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("layout version " + std::to_string(kShmLayoutVersion + 41)), std::string::npos) << what;
    EXPECT_NE(what.find("speaks version " + std::to_string(kShmLayoutVersion)), std::string::npos) << what;
  }
  UnlinkShm(name);
}

TEST(ShmTransport, MissingServerTimesOutWithClearMessage) {
  try {
    ShmClient::Open(UniqueName("none"), 0.05);
    FAIL();
  } catch (const HalError& e) {
    EXPECT_NE(std::string(e.what()).find("no simulator appeared"), std::string::npos) << e.what();
  }
}

TEST(ShmTransport, SecondServerOnTheSameNameIsRefused) {
  const std::string name = UniqueName("dup");
  auto server = ShmServer::Create(name, SyncMode::kLockstep);
  EXPECT_THROW(ShmServer::Create(name, SyncMode::kLockstep), HalError);
}

TEST(RobotInterface, BackendsAndErrors) {
  HalOptions options;
  options.backend = "ethercat";
  EXPECT_THROW(MakeRobotInterface(options), HalError);
  options.backend = "canbus";
  EXPECT_THROW(MakeRobotInterface(options), HalError);
  options.backend = "sim";
  options.shm_name = UniqueName("iface");
  auto server = ShmServer::Create(options.shm_name, SyncMode::kLockstep);
  auto robot = MakeRobotInterface(options);
  EXPECT_TRUE(robot->is_lockstep());
  RobotState s;
  s.sequence = 1;
  server->PublishState(s);
  RobotState got;
  EXPECT_EQ(robot->ReadState(got, 100000000), HalStatus::kOk);
  EXPECT_EQ(robot->ReadState(got, 10000000), HalStatus::kTimeout);
}

}  // namespace
}  // namespace stride::hal

namespace stride::hal {
namespace {

TEST(ShmTransport, DepthRingDeliversNewestFrameAndCountsDropped) {
  const std::string name = "/stride-test-depth-" + std::to_string(getpid());
  auto server = ShmServer::Create(name, SyncMode::kLockstep);
  auto client = ShmClient::Open(name, 1.0);
  std::vector<float> pixels(kMaxDepthPixels), out(kMaxDepthPixels);
  DepthFrameHeader h, got;
  std::uint64_t dropped = 0;
  EXPECT_FALSE(client->ReadLatestDepthFrame(got, out.data(), dropped));
  h.width = 424;
  h.height = 240;
  h.fx = 216.5;
  for (int frame = 1; frame <= 5; ++frame) {
    for (int i = 0; i < h.width * h.height; ++i) pixels[i] = frame + i * 1e-6f;
    h.stamp_ns = frame * 66666667LL;
    server->PublishDepthFrame(h, pixels.data());
    if (frame == 1 || frame == 5) {
      ASSERT_TRUE(client->ReadLatestDepthFrame(got, out.data(), dropped));
      EXPECT_EQ(got.sequence, static_cast<std::uint64_t>(frame));
      EXPECT_EQ(got.stamp_ns, frame * 66666667LL);
      EXPECT_DOUBLE_EQ(got.fx, 216.5);
      EXPECT_FLOAT_EQ(out[1000], frame + 1000 * 1e-6f);
      EXPECT_FLOAT_EQ(out[424 * 240 - 1], frame + (424 * 240 - 1) * 1e-6f);
      EXPECT_FALSE(client->ReadLatestDepthFrame(got, out.data(), dropped));  // nothing new
    }
  }
  EXPECT_EQ(dropped, 3u);  // frames 2, 3, 4 were never read
}

}  // namespace
}  // namespace stride::hal

// Hardening against a hostile or broken peer and a planted segment (issue 10, defect 7).
namespace stride::hal {
namespace {

std::string Name(const char* tag) {
  static int n = 0;
  return "/stride-test-hard-" + std::string(tag) + "-" + std::to_string(getpid()) + "-" + std::to_string(++n);
}

RobotState StateNumber(std::uint64_t k) {
  RobotState s;
  s.sequence = k;
  s.stamp_ns = static_cast<std::int64_t>(k) * 2500000;
  return s;
}

mode_t SegmentMode(const std::string& name) {
  const int fd = shm_open(name.c_str(), O_RDONLY, 0);
  struct stat st {};
  fstat(fd, &st);
  close(fd);
  return st.st_mode & 07777;
}

TEST(ShmHardening, NamesAreUnpredictableAndChecked) {
  const std::string a = MakeShmName(), b = MakeShmName();
  EXPECT_NE(a, b);
  const std::regex shape("/stride-" + std::to_string(getpid()) + "-[0-9]+-[0-9a-f]{16}");
  EXPECT_TRUE(std::regex_match(a, shape)) << a;
  // 64 random bits: two names of the same process and counter position never share them
  EXPECT_NE(a.substr(a.size() - 16), b.substr(b.size() - 16));
  EXPECT_NO_THROW(CheckShmName(a));
  for (const std::string& bad :
       std::vector<std::string>{"", "/", "stride-1", "/a/b", "/..", "/x y", "/" + std::string(201, 'x')}) {
    EXPECT_THROW(CheckShmName(bad), HalError) << "'" << bad << "'";
  }
  EXPECT_THROW(ShmServer::Create("/a/b", SyncMode::kLockstep), HalError);
  EXPECT_THROW(ShmClient::Open("/a/b", 0.01), HalError);
}

TEST(ShmHardening, TheServersSegmentIsPrivateWhateverTheUmask) {
  const std::string name = Name("umask");
  const mode_t old = umask(0277);  // would leave 0400: the client could not open it for writing
  auto server = ShmServer::Create(name, SyncMode::kLockstep);
  umask(old);
  EXPECT_EQ(SegmentMode(name), 0600u);
  EXPECT_NO_THROW(ShmClient::Open(name, 0.5));
}

TEST(ShmHardening, ASegmentOthersMayOpenIsRefused) {
  const std::string name = Name("mode");
  CreateShmWithVersionForTest(name, kShmLayoutVersion);
  const int fd = shm_open(name.c_str(), O_RDWR, 0);
  ASSERT_EQ(fchmod(fd, 0666), 0);
  close(fd);
  try {
    ShmClient::Open(name, 0.5);
    ADD_FAILURE() << "attached to a segment with mode 0666";
  } catch (const HalError& e) {
    EXPECT_NE(std::string(e.what()).find("has mode 0666: group or others may open it"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("refusing to attach"), std::string::npos) << e.what();
  }
  EXPECT_EQ(ShmObserver::TryOpen(name), nullptr);
  UnlinkShm(name);
}

TEST(ShmHardening, ASegmentOfAnotherUserIsRefused) {
  if (geteuid() != 0) GTEST_SKIP() << "needs root to give a segment to another user";
  const std::string name = Name("owner");
  auto server = ShmServer::Create(name, SyncMode::kLockstep);
  const int fd = shm_open(name.c_str(), O_RDWR, 0);
  ASSERT_EQ(fchown(fd, 65534, 65534), 0) << std::strerror(errno);  // nobody
  close(fd);
  try {
    ShmClient::Open(name, 0.5);
    ADD_FAILURE() << "attached to another user's segment";
  } catch (const HalError& e) {
    EXPECT_NE(std::string(e.what()).find("is owned by uid 65534, not by this user (uid 0)"), std::string::npos)
        << e.what();
  }
  EXPECT_EQ(ShmObserver::TryOpen(name), nullptr);
}

TEST(ShmHardening, AnExistingNameIsNeverTakenOver) {
  const std::string name = Name("planted");
  // a planted object (here: ours, but not made by a server) under the name
  const int fd = shm_open(name.c_str(), O_CREAT | O_EXCL | O_RDWR, 0600);
  ASSERT_GE(fd, 0);
  close(fd);
  try {
    ShmServer::Create(name, SyncMode::kLockstep);
    ADD_FAILURE();
  } catch (const HalError& e) {
    EXPECT_NE(std::string(e.what()).find("cannot create: File exists"), std::string::npos) << e.what();
  }
  UnlinkShm(name);
}

// A peer that flips a bit of a shared seqlock sequence (odd: "being written" for ever)
// blocks one read; the writer's next write, from its own copy, makes the link work again.
TEST(ShmHardening, AFlippedSequenceBitDoesNotBreakTheLinkForGood) {
  const std::string name = Name("seq");
  auto server = ShmServer::Create(name, SyncMode::kLockstep);
  auto client = ShmClient::Open(name, 1.0);
  ShmLayout* peer = MapShmForTest(name);
  RobotState got;
  server->PublishState(StateNumber(1));
  ASSERT_EQ(client->WaitForState(100000000, got), WaitResult::kReady);
  peer->state.sequence.fetch_xor(1);
  server->PublishState(StateNumber(2));
  ASSERT_EQ(client->WaitForState(200000000, got), WaitResult::kReady);
  EXPECT_EQ(got.sequence, 2u);

  JointCommand command = MakeDampingCommand(1, 1, 2.0), received;
  client->SendCommand(command);
  ASSERT_EQ(server->WaitForCommand(100000000, received), WaitResult::kReady);
  peer->command.sequence.fetch_xor(1);
  command.sequence = 2;
  client->SendCommand(command);
  ASSERT_EQ(server->WaitForCommand(200000000, received), WaitResult::kReady);
  EXPECT_EQ(received.sequence, 2u);
  UnmapShmForTest(peer);
}

// Everything after the header overwritten with 0xff (events, seqlocks, flags): the
// reader neither aborts nor takes garbage for a state; the link recovers with the next
// write. (POSIX semaphores in that place made glibc abort the controller.)
TEST(ShmHardening, AScribbledSegmentNeverAbortsEitherSide) {
  const std::string name = Name("scribble");
  auto server = ShmServer::Create(name, SyncMode::kLockstep);
  auto client = ShmClient::Open(name, 1.0);
  ShmLayout* peer = MapShmForTest(name);
  auto* bytes = reinterpret_cast<unsigned char*>(&peer->state_ready);
  std::memset(bytes, 0xff, reinterpret_cast<unsigned char*>(&peer->depth_frames_written) - bytes);
  RobotState got;
  JointCommand received;
  EXPECT_EQ(client->WaitForState(50000000, got), WaitResult::kTimeout);  // sequence odd: no state
  EXPECT_EQ(server->WaitForCommand(50000000, received), WaitResult::kTimeout);
  // the event counters wrap around without harm
  server->PublishState(StateNumber(9));
  ASSERT_EQ(client->WaitForState(200000000, got), WaitResult::kReady);
  EXPECT_EQ(got.sequence, 9u);
  client->SendCommand(MakeDampingCommand(3, 9, 2.0));
  ASSERT_EQ(server->WaitForCommand(200000000, received), WaitResult::kReady);
  EXPECT_EQ(received.sequence, 3u);
  EXPECT_EQ(client->errors().wait_errors + server->errors().wait_errors, 0u);
  UnmapShmForTest(peer);
}

long FailingFutex(std::uint32_t*, int, std::uint32_t, const void*) {
  errno = EINVAL;
  return -1;
}

// A failing wait or wake is a status with its errno, not an abort and not a silent timeout.
TEST(ShmHardening, FutexErrorsAreReportedAsLinkErrors) {
  const std::string name = Name("futex");
  auto server = ShmServer::Create(name, SyncMode::kLockstep);
  HalOptions options;
  options.shm_name = name;
  auto robot = MakeRobotInterface(options);
  SetFutexCallForTest(FailingFutex);
  RobotState got;
  const HalStatus status = robot->ReadState(got, 100000000);
  JointCommand received;
  const WaitResult wait = server->WaitForCommand(100000000, received);
  server->PublishState(StateNumber(1));  // the wake fails; the state is still there
  SetFutexCallForTest(nullptr);
  EXPECT_EQ(status, HalStatus::kError);
  EXPECT_EQ(robot->error_number(), EINVAL);
  EXPECT_EQ(robot->counters().link_errors, 1u);
  EXPECT_EQ(wait, WaitResult::kError);
  EXPECT_EQ(server->errors().wait_errors, 1u);
  EXPECT_EQ(server->errors().post_errors, 1u);
  EXPECT_EQ(server->errors().last_errno, EINVAL);
  EXPECT_EQ(robot->ReadState(got, 100000000), HalStatus::kOk);  // a poll finds it
}

// A peer that dies without a word (no shutdown flag): the reader times out, it does not hang.
TEST(ShmHardening, APeerThatDiesLeavesAStaleLinkNotAHang) {
  const std::string name = Name("death");
  auto server = ShmServer::Create(name, SyncMode::kLockstep);
  const pid_t child = fork();
  if (child == 0) {
    auto client = ShmClient::Open(name, 1.0);
    client->SendCommand(MakeDampingCommand(1, 0, 2.0));
    _exit(0);  // no destructor
  }
  int status = 0;
  waitpid(child, &status, 0);
  JointCommand received;
  EXPECT_EQ(server->WaitForCommand(100000000, received), WaitResult::kReady);
  EXPECT_EQ(server->WaitForCommand(50000000, received), WaitResult::kTimeout);
  EXPECT_TRUE(server->client_attached());  // it never said goodbye: the heartbeat ages instead
  EXPECT_GT(server->ClientHeartbeatAgeNs(), 50000000);
}

// Found by tests/fuzz (shm_segment_fuzzer, corpus/shm_segment_fuzzer/crash-heartbeat-int64-min):
// now - INT64_MIN overflowed (UBSan: signed integer overflow) in both heartbeat ages.
TEST(ShmHardening, AHeartbeatStampFromTheFarPastIsAsOldAsCanBe) {
  const std::string name = Name("heartbeat");
  auto server = ShmServer::Create(name, SyncMode::kLockstep);
  auto client = ShmClient::Open(name, 1.0);
  ShmLayout* peer = MapShmForTest(name);
  constexpr std::int64_t kHourNs = 3600LL * 1000000000;
  for (const std::int64_t stamp : {INT64_MIN, INT64_MIN + 1, -200 * 365 * 24 * kHourNs}) {
    peer->server_heartbeat_ns.store(stamp);
    peer->client_heartbeat_ns.store(stamp);
    EXPECT_GT(client->ServerHeartbeatAgeNs(), kHourNs) << stamp;  // long lost
    EXPECT_GT(server->ClientHeartbeatAgeNs(), kHourNs) << stamp;
  }
  peer->server_heartbeat_ns.store(INT64_MIN);
  peer->client_heartbeat_ns.store(INT64_MIN);
  EXPECT_EQ(client->ServerHeartbeatAgeNs(), INT64_MAX);
  EXPECT_EQ(server->ClientHeartbeatAgeNs(), INT64_MAX);
  peer->client_heartbeat_ns.store(INT64_MAX);  // from the future: an age below zero, no overflow
  EXPECT_LT(server->ClientHeartbeatAgeNs(), 0);
  UnmapShmForTest(peer);
}

TEST(ShmHardening, ACommandWithAnUnknownDriveModeIsNeverSent) {
  const std::string name = Name("mode-byte");
  auto server = ShmServer::Create(name, SyncMode::kLockstep);
  HalOptions options;
  options.shm_name = name;
  options.kd_damping = 3.5;
  auto robot = MakeRobotInterface(options);
  JointCommand command;
  command.sequence = 4;
  command.state_sequence = 3;
  command.mode.fill(DriveMode::kPdTorque);
  command.kp.fill(100.0);
  command.mode[7] = static_cast<DriveMode>(9);
  robot->WriteCommand(command);
  JointCommand received;
  ASSERT_EQ(server->WaitForCommand(100000000, received), WaitResult::kReady);
  EXPECT_EQ(received.sequence, 4u);
  EXPECT_EQ(received.state_sequence, 3u);
  for (int j = 0; j < kNumJoints; ++j) {
    EXPECT_EQ(received.mode[j], DriveMode::kDamping) << j;
    EXPECT_DOUBLE_EQ(received.kd[j], 3.5);
    EXPECT_DOUBLE_EQ(received.kp[j], 0.0);
  }
  EXPECT_EQ(robot->counters().commands_blocked, 1u);
}

}  // namespace
}  // namespace stride::hal
