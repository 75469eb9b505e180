#include "hal/shm_transport.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <thread>
#include <vector>

#include "hal/robot_interface.h"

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
