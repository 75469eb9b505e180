// The controller's run loop against a fake HAL backend: what it reads and writes, how
// each run ends (shutdown, stale state, stop request), that the real-time path does not
// allocate, and the summary it leaves.
#include "app/controller_runtime.h"

#include <gtest/gtest.h>

#include <array>
#include <time.h>

#include <csignal>
#include <filesystem>

#include "common/json_file.h"
#include "test_support/malloc_counter.h"
#include "test_support/test_paths.h"

namespace stride::app {
namespace {

// Scripted backend: hands out `states` consecutive states of a robot held in the stand
// pose (400 Hz stamps), then shuts down or times out; records every command. Set
// `stop_after` to raise *stop once that many states were read. Allocates nothing
// after construction.
class FakeRobot final : public hal::RobotInterface {
 public:
  enum class End { kShutdown, kTimeout, kError };
  FakeRobot(const model::RobotModel& model, std::uint64_t states, End end, bool lockstep = true)
      : states_(states), end_(end), lockstep_(lockstep), q_stand_(model.KeyframeJoints("stand")),
        base_height_(model.KeyframeBaseHeight("stand")) {}

  hal::HalStatus ReadState(hal::RobotState& state, std::int64_t timeout_ns) override {
    last_timeout_ns = timeout_ns;
    if (stop != nullptr && reads == stop_after) *stop = SIGTERM;
    if (reads == states_) {
      switch (end_) {
        case End::kShutdown: return hal::HalStatus::kShutdown;
        case End::kTimeout: return hal::HalStatus::kTimeout;
        case End::kError: return hal::HalStatus::kError;
      }
    }
    if (!lockstep_) {
      // real time: a state every 0.2 ms (the planner thread gets time to plan)
      const timespec period{0, 200000};
      nanosleep(&period, nullptr);
    }
    ++reads;
    state = hal::RobotState{};
    state.sequence = reads;
    state.stamp_ns = static_cast<std::int64_t>(reads) * 2500000;
    for (int j = 0; j < hal::kNumJoints; ++j) state.q[j] = q_stand_[j];
    state.truth.valid = 1;
    state.truth.p_world_base = {0, 0, base_height_};
    return hal::HalStatus::kOk;
  }
  void WriteCommand(const hal::JointCommand& command) override {
    ++writes;
    if (command.state_sequence != reads && command.mode[0] != hal::DriveMode::kDamping) ++answers_wrong_state;
    last = command;
  }
  bool ReadDepthFrame(hal::DepthFrameHeader&, float*) override { return false; }
  std::uint64_t depth_frames_dropped() const override { return 0; }
  bool is_lockstep() const override { return lockstep_; }
  const char* name() const override { return "fake"; }

  std::uint64_t reads = 0, writes = 0, answers_wrong_state = 0, stop_after = 0;
  std::int64_t last_timeout_ns = 0;
  volatile std::sig_atomic_t* stop = nullptr;
  hal::JointCommand last;

 private:
  std::uint64_t states_;
  End end_;
  bool lockstep_;
  model::Vector12 q_stand_;
  double base_height_;
};

class ControllerRuntimeTest : public ::testing::Test {
 protected:
  ControllerRuntimeTest()
      : config_(LoadControllerConfig(testing::SourcePath("config/controller/default.yaml"))),
        model_(testing::SourcePath(config_.model)) {}
  ControllerConfig config_;
  model::RobotModel model_;
};

TEST_F(ControllerRuntimeTest, AnswersEveryStateUntilTheRobotShutsDown) {
  ControllerRuntime runtime(config_, model_, STRIDE_SOURCE_DIR, {}, nullptr);
  FakeRobot robot(model_, 500, FakeRobot::End::kShutdown);
  const RunReport& report = runtime.Run(robot, nullptr);
  EXPECT_EQ(report.end, RunEnd::kRobotShutdown);
  EXPECT_EQ(robot.reads, 500u);
  // one command per state, each answering it, and the damping command when the peer
  // shut down: the drives never keep the last standing gains
  EXPECT_EQ(robot.writes, 501u);
  EXPECT_EQ(robot.answers_wrong_state, 0u);
  EXPECT_EQ(robot.last.sequence, 501u);
  for (int j = 0; j < hal::kNumJoints; ++j) EXPECT_EQ(robot.last.mode[j], hal::DriveMode::kDamping);
  EXPECT_FALSE(runtime.loop().safety().latched()) << "a normal end, not a fault";
  EXPECT_EQ(robot.last_timeout_ns, static_cast<std::int64_t>(config_.hal.state_timeout_s * 1e9));
  EXPECT_EQ(report.tick_us.size(), 500u);
  EXPECT_EQ(runtime.loop().stats().ticks, 500u);
}

TEST_F(ControllerRuntimeTest, StaleStateSendsDampingAndLatches) {
  ControllerRuntime runtime(config_, model_, STRIDE_SOURCE_DIR, {}, nullptr);
  FakeRobot robot(model_, 100, FakeRobot::End::kTimeout);
  EXPECT_EQ(runtime.Run(robot, nullptr).end, RunEnd::kStaleState);
  EXPECT_EQ(robot.writes, 101u);  // 100 answers and the damping command
  for (int j = 0; j < hal::kNumJoints; ++j) {
    EXPECT_EQ(robot.last.mode[j], hal::DriveMode::kDamping);
    EXPECT_EQ(robot.last.kd[j], config_.safety.kd_damping);
  }
  EXPECT_EQ(robot.last.sequence, 101u);
  EXPECT_TRUE(runtime.loop().safety().latched());
  EXPECT_EQ(runtime.loop().safety().reason(), SafetyReason::kStaleState);
}

TEST_F(ControllerRuntimeTest, LinkErrorSendsDampingAndLatches) {
  ControllerRuntime runtime(config_, model_, STRIDE_SOURCE_DIR, {}, nullptr);
  FakeRobot robot(model_, 100, FakeRobot::End::kError);
  EXPECT_EQ(runtime.Run(robot, nullptr).end, RunEnd::kLinkError);
  EXPECT_EQ(robot.writes, 101u);
  for (int j = 0; j < hal::kNumJoints; ++j) EXPECT_EQ(robot.last.mode[j], hal::DriveMode::kDamping);
  EXPECT_TRUE(runtime.loop().safety().latched());
  const auto dir = std::filesystem::temp_directory_path() / "stride_runtime_link_error";
  std::filesystem::remove_all(dir);
  runtime.WriteSummary(dir.string(), robot, {});
  nlohmann::json j = common::ReadJsonFile((dir / "controller_summary.json").string());
  EXPECT_EQ(j["exit_reason"].get<std::string>(), "link_error");
  EXPECT_EQ(j["hal_link_errors"].get<int>(), 0);  // the fake counts none
  std::filesystem::remove_all(dir);
}

TEST_F(ControllerRuntimeTest, StopRequestSendsOneDampingCommandAndEnds) {
  ControllerRuntime runtime(config_, model_, STRIDE_SOURCE_DIR, {}, nullptr);
  FakeRobot robot(model_, 1000, FakeRobot::End::kShutdown);
  volatile std::sig_atomic_t stop = 0;
  robot.stop = &stop;
  robot.stop_after = 40;
  const RunReport& report = runtime.Run(robot, &stop);
  EXPECT_EQ(report.end, RunEnd::kStopRequested);
  EXPECT_EQ(report.stop_signal, SIGTERM);
  // raised while waiting for the 41st state: 40 answers, then the damping command
  // instead of an answer to the 41st
  EXPECT_EQ(robot.reads, 41u);
  EXPECT_EQ(robot.writes, 41u);
  EXPECT_EQ(robot.last.mode[0], hal::DriveMode::kDamping);
}

// real time: the control thread walks without allocating while the planner thread plans
TEST_F(ControllerRuntimeTest, RealTimeWalkingRunDoesNotAllocateInTheControlThread) {
  if (!testing::kMallocCounterAvailable) GTEST_SKIP() << "malloc is owned by the sanitizer";
  const command::CommandTimeline timeline = {{0.0, command::Behavior::kWalk, "trot", {0.2, 0.0, 0.0}}};
  ControllerRuntime runtime(config_, model_, STRIDE_SOURCE_DIR, timeline, nullptr);
  // stand-up, takeover and the first plans first (the planner thread starts here)
  const auto takeover = static_cast<std::uint64_t>(
      (config_.stand.duration_s + config_.locomotion.stand_hold_s) / 0.0025) + 200;
  FakeRobot warm_up(model_, takeover, FakeRobot::End::kShutdown, /*lockstep=*/false);
  runtime.Run(warm_up, nullptr);
  ASSERT_TRUE(runtime.loop().locomotion()->started());
  FakeRobot continued(model_, takeover + 400, FakeRobot::End::kShutdown, /*lockstep=*/false);
  continued.reads = takeover;  // the stamps go on where the warm-up ended
  std::size_t allocations = 0;
  {
    testing::MallocCounter counter;
    runtime.Run(continued, nullptr);
    allocations = counter.count();
  }
  runtime.Finish();
  EXPECT_EQ(continued.writes, 401u);  // 400 answers and the damping command at the shutdown
  EXPECT_EQ(continued.answers_wrong_state, 0u);
  EXPECT_EQ(runtime.loop().locomotion()->scheduler().mode(), gait::GaitMode::kWalk);
  EXPECT_GT(runtime.loop().locomotion()->stats().plans_received, 0u);
  EXPECT_EQ(allocations, 0u);
}

// lock-step: the planner runs in the control thread between ticks, on the tick count
TEST_F(ControllerRuntimeTest, LockStepRunsThePlannerBetweenTicks) {
  const command::CommandTimeline timeline = {{0.0, command::Behavior::kWalk, "trot", {0.2, 0.0, 0.0}}};
  ControllerRuntime runtime(config_, model_, STRIDE_SOURCE_DIR, timeline, nullptr);
  const auto takeover = static_cast<std::uint64_t>(
      (config_.stand.duration_s + config_.locomotion.stand_hold_s) / 0.0025);
  FakeRobot robot(model_, takeover + 400, FakeRobot::End::kShutdown);
  runtime.Run(robot, nullptr);
  const auto cycles = runtime.loop().locomotion()->planner_stats().cycles;
  const auto every = static_cast<std::uint64_t>(config_.locomotion.replan_every_n_ticks);
  EXPECT_GE(cycles, 400 / every - 2);
  EXPECT_LE(cycles, 400 / every + 2);
  EXPECT_EQ(runtime.loop().locomotion()->stats().plans_received, cycles);
}

TEST_F(ControllerRuntimeTest, SummaryNamesHowTheRunEnded) {
  ControllerRuntime runtime(config_, model_, STRIDE_SOURCE_DIR, {}, nullptr);
  FakeRobot robot(model_, 50, FakeRobot::End::kTimeout);
  runtime.Run(robot, nullptr);
  const auto dir = std::filesystem::temp_directory_path() / "stride_runtime_summary";
  std::filesystem::remove_all(dir);
  runtime.WriteSummary(dir.string(), robot, {.accepted = 3, .rejected = 1});
  nlohmann::json j = common::ReadJsonFile((dir / "controller_summary.json").string());
  EXPECT_EQ(j["exit_reason"].get<std::string>(), "stale_state");
  EXPECT_EQ(j["ticks"].get<int>(), 50);
  EXPECT_TRUE(j["safety_latched"].get<bool>());
  EXPECT_EQ(j["safety_reason"].get<std::string>(), "stale_state");
  EXPECT_FALSE(j.contains("wbc_solves"));  // no locomotion pipeline: no locomotion keys
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace stride::app
