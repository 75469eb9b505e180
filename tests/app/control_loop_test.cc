// The controller tick: what it commands, and that it never allocates.
#include "app/control_loop.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>

#include "test_support/malloc_counter.h"
#include "test_support/test_paths.h"

namespace stride::app {
namespace {

class ControlLoopTest : public ::testing::Test {
 protected:
  ControlLoopTest()
      : config_(LoadControllerConfig(testing::SourcePath("config/controller/default.yaml"))),
        model_(testing::SourcePath(config_.model)) {}

  hal::RobotState StandingState(std::uint64_t k) const {
    hal::RobotState s;
    s.sequence = k;
    s.stamp_ns = static_cast<std::int64_t>(k) * 2500000;
    const auto q = model_.KeyframeJoints("crouch");
    for (int j = 0; j < hal::kNumJoints; ++j) s.q[j] = q[j];
    s.truth.valid = 1;
    s.truth.p_world_base = {0, 0, 0.26};
    return s;
  }

  ControllerConfig config_;
  model::RobotModel model_;
};

TEST_F(ControlLoopTest, StandUpTargetsMoveFromStartToNominal) {
  ControlLoop loop(config_, model_);
  hal::JointCommand c;
  loop.Tick(StandingState(1), c);
  const auto crouch = model_.KeyframeJoints("crouch");
  const auto stand = model_.KeyframeJoints("stand");
  EXPECT_EQ(c.mode[1], hal::DriveMode::kPdTorque);
  EXPECT_NEAR(c.q_des[1], crouch[1], 1e-9);
  const auto steps = static_cast<std::uint64_t>(config_.stand.duration_s / 0.0025) + 2;
  for (std::uint64_t k = 2; k <= steps; ++k) loop.Tick(StandingState(k), c);
  for (int j = 0; j < hal::kNumJoints; ++j) EXPECT_NEAR(c.q_des[j], stand[j], 1e-9);
  EXPECT_EQ(c.state_sequence, steps);
  // holding torques carry the weight: knees push (signs differ front/hind)
  EXPECT_GT(std::abs(c.tau_ff[2]), 5.0);
  EXPECT_FALSE(loop.safety().latched());
}

TEST_F(ControlLoopTest, StateWithoutEstimateLatchesDamping) {
  ControlLoop loop(config_, model_);
  auto s = StandingState(1);
  s.truth.valid = 0;
  hal::JointCommand c;
  loop.Tick(s, c);
  EXPECT_EQ(loop.safety().reason(), SafetyReason::kNoEstimate);
  EXPECT_EQ(c.mode[0], hal::DriveMode::kDamping);
}

TEST_F(ControlLoopTest, StaleStateReportLatches) {
  ControlLoop loop(config_, model_);
  loop.ReportStaleState();
  hal::JointCommand c;
  loop.Tick(StandingState(1), c);
  EXPECT_EQ(c.mode[0], hal::DriveMode::kDamping);
  EXPECT_EQ(loop.safety().reason(), SafetyReason::kStaleState);
}

TEST_F(ControlLoopTest, TickDoesNotAllocate) {
  if (!testing::kMallocCounterAvailable) GTEST_SKIP() << "malloc is owned by the sanitizer";
  ControlLoop loop(config_, model_);
  hal::JointCommand c;
  loop.Tick(StandingState(1), c);  // first tick may touch lazily created state
  std::size_t allocations = 0;
  {
    testing::MallocCounter counter;
    for (std::uint64_t k = 2; k < 200; ++k) loop.Tick(StandingState(k), c);
    allocations = counter.count();
  }
  EXPECT_EQ(allocations, 0u);
  // the counter does see allocations (the check can fail)
  static void* (*volatile allocate)(std::size_t) = std::malloc;
  testing::MallocCounter counter;
  void* p = allocate(64);
  EXPECT_GE(counter.count(), 1u);
  std::free(p);
}

TEST_F(ControlLoopTest, WalkingTicksDoNotAllocate) {
  if (!testing::kMallocCounterAvailable) GTEST_SKIP() << "malloc is owned by the sanitizer";
  // operator: trot forward from the start; the pipeline takes over after the stand-up
  std::vector<OperatorCommand> commands = {{0.0, true, "trot", {0.3, 0.0, 0.0}}};
  ControlLoop loop(config_, model_, STRIDE_SOURCE_DIR, commands);
  ASSERT_NE(loop.locomotion(), nullptr);
  const auto stand = model_.KeyframeJoints("stand");
  auto state = [&](std::uint64_t k) {
    hal::RobotState s = StandingState(k);
    for (int j = 0; j < hal::kNumJoints; ++j) s.q[j] = stand[j];
    s.truth.p_world_base = {0, 0, model_.KeyframeBaseHeight("stand")};
    return s;
  };
  hal::JointCommand c;
  const auto takeover = static_cast<std::uint64_t>(
      (config_.stand.duration_s + config_.locomotion.stand_hold_s) / 0.0025) + 2;
  std::uint64_t k = 1;
  for (; k <= takeover + 40; ++k) {  // stand-up, takeover, first plans
    loop.Tick(state(k), c);
    loop.locomotion()->RunPlanner();
  }
  ASSERT_TRUE(loop.locomotion()->started());
  std::size_t allocations = 0, swing_ticks = 0, planner_cycles = 0;
  for (; k <= takeover + 600; ++k) {
    {
      testing::MallocCounter counter;
      loop.Tick(state(k), c);
      allocations += counter.count();
    }
    for (int leg = 0; leg < 4; ++leg) swing_ticks += !loop.locomotion()->scheduler().stance(leg);
    planner_cycles += loop.locomotion()->RunPlanner();  // between ticks, as in lock-step
  }
  EXPECT_EQ(allocations, 0u);
  // the counted ticks really walked: legs in swing, plans arriving, WBC torques out
  EXPECT_EQ(loop.locomotion()->scheduler().mode(), GaitMode::kWalk);
  EXPECT_GT(swing_ticks, 400u);
  EXPECT_GT(planner_cycles, 20u);
  EXPECT_GT(loop.locomotion()->stats().plans_received, 20u);
  EXPECT_EQ(c.mode[0], hal::DriveMode::kPdTorque);
  EXPECT_FALSE(loop.safety().latched());
}

}  // namespace
}  // namespace stride::app
