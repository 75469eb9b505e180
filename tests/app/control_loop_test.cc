// The controller tick: what it commands, and that it never allocates.
#include "app/control_loop.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>

#include "test_support/malloc_counter.h"
#include "test_support/test_paths.h"

namespace stride::app {
namespace {

// the torque a drive produces for `c` at the measured state `s` (hal::DriveMode)
double DriveTorque(const hal::JointCommand& c, const hal::RobotState& s, int j) {
  if (c.mode[j] == hal::DriveMode::kDamping) return -c.kd[j] * s.qd[j];
  return c.tau_ff[j] + c.kp[j] * (c.q_des[j] - s.q[j]) + c.kd[j] * (c.qd_des[j] - s.qd[j]);
}

class ControlLoopTest : public ::testing::Test {
 protected:
  ControlLoopTest()
      : config_(LoadControllerConfig(testing::SourcePath("config/controller/ground_truth.yaml"))),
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
  // the same state with the robot stood up (stand keyframe joints and base height)
  hal::RobotState StoodUpState(std::uint64_t k) const {
    hal::RobotState s = StandingState(k);
    const auto q = model_.KeyframeJoints("stand");
    for (int j = 0; j < hal::kNumJoints; ++j) s.q[j] = q[j];
    s.truth.p_world_base = {0, 0, model_.KeyframeBaseHeight("stand")};
    return s;
  }
  // sagged under the drives' damping: half way from the stand pose to the crouch, at rest
  hal::RobotState SaggedState(std::uint64_t k) const {
    hal::RobotState s = StandingState(k);
    const auto crouch = model_.KeyframeJoints("crouch");
    const auto stand = model_.KeyframeJoints("stand");
    for (int j = 0; j < hal::kNumJoints; ++j) s.q[j] = 0.5 * (crouch[j] + stand[j]);
    s.truth.p_world_base = {0, 0, 0.40};
    return s;
  }
  std::uint64_t TakeoverTicks() const {
    return static_cast<std::uint64_t>((config_.stand.duration_s + config_.locomotion.stand_hold_s) / 0.0025) + 2;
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
  for (std::uint64_t k = 2; k <= steps; ++k) {
    // the joints follow q* (a robot left in the crouch would have the PD torque bounded)
    hal::RobotState s = StandingState(k);
    for (int j = 0; j < hal::kNumJoints; ++j) s.q[j] = c.q_des[j];
    loop.Tick(s, c);
  }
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

// a stall (SIGSTOP, a lost link): the next state is 1 s later; the robot sagged under
// the drives' watchdog damping meanwhile, so the loop must not resume the stand gains
TEST_F(ControlLoopTest, StateGapAfterAStallLatchesDamping) {
  ControlLoop loop(config_, model_);
  hal::JointCommand c;
  for (std::uint64_t k = 1; k <= 100; ++k) loop.Tick(StoodUpState(k), c);
  ASSERT_EQ(c.mode[0], hal::DriveMode::kPdTorque);
  loop.Tick(StoodUpState(100 + 400), c);  // 400 periods = 1 s later
  EXPECT_EQ(loop.safety().reason(), SafetyReason::kStateGap);
  EXPECT_NEAR(loop.stats().max_state_gap_s, 1.0, 1e-9);
  for (std::uint64_t k = 501; k < 600; ++k) {
    loop.Tick(StoodUpState(k), c);
    for (int j = 0; j < hal::kNumJoints; ++j) ASSERT_EQ(c.mode[j], hal::DriveMode::kDamping);
  }
}

TEST_F(ControlLoopTest, DrivesDampingLongerThanTheLimitLatches) {
  ControlLoop loop(config_, model_);
  hal::JointCommand c;
  std::uint64_t k = 1;
  // during the start grace the drives still damp (no command arrived yet): no latch
  for (; k <= static_cast<std::uint64_t>(config_.timing.start_grace_ticks); ++k) {
    auto s = StoodUpState(k);
    s.drive_status.fill(hal::DriveStatus::kWatchdogDamping);
    loop.Tick(s, c);
  }
  for (; k <= 100; ++k) loop.Tick(StoodUpState(k), c);
  EXPECT_FALSE(loop.safety().latched());
  // a blip of two damped states (5 ms) is counted, not latched
  for (int i = 0; i < 2; ++i, ++k) {
    auto s = StoodUpState(k);
    s.drive_status[4] = hal::DriveStatus::kWatchdogDamping;
    loop.Tick(s, c);
  }
  loop.Tick(StoodUpState(k++), c);
  EXPECT_FALSE(loop.safety().latched());
  EXPECT_EQ(loop.stats().drive_damped_states, 2u);
  // one late state (a 25 ms gap, below the gap limit) that shows damping: not a damped
  // period (seen in a loaded real-time run)
  k += 9;
  {
    auto s = StoodUpState(k++);
    s.drive_status[1] = hal::DriveStatus::kWatchdogDamping;
    loop.Tick(s, c);
  }
  loop.Tick(StoodUpState(k++), c);
  EXPECT_FALSE(loop.safety().latched()) << ToString(loop.safety().reason());
  // damping beyond timing.max_drive_damping_s latches (counted from the first damped state)
  const int damped = static_cast<int>(config_.timing.max_drive_damping_s / 0.0025) + 2;
  for (int i = 0; i < damped; ++i, ++k) {
    auto s = StoodUpState(k);
    s.drive_status[7] = hal::DriveStatus::kWatchdogDamping;
    loop.Tick(s, c);
  }
  EXPECT_EQ(loop.safety().reason(), SafetyReason::kDrivesDamped);
  EXPECT_EQ(c.mode[0], hal::DriveMode::kDamping);
}

TEST_F(ControlLoopTest, DeadlineOverrunsAreCountedAndLatchWhenTheyPersist) {
  ControlLoop loop(config_, model_);
  hal::JointCommand c;
  std::uint64_t k = 1;
  loop.Tick(StoodUpState(k++), c);
  const int n = config_.timing.max_consecutive_overruns;
  const double late = 1.2 * config_.timing.tick_overrun_s;
  for (int i = 0; i < n - 1; ++i) loop.ReportTickDuration(late, true);
  loop.ReportTickDuration(0.1 * config_.timing.tick_overrun_s, true);  // the run is broken
  for (int i = 0; i < n - 1; ++i) loop.ReportTickDuration(late, true);
  EXPECT_FALSE(loop.safety().latched());
  EXPECT_EQ(loop.stats().deadline_overruns, static_cast<std::uint64_t>(2 * (n - 1)));
  loop.ReportTickDuration(late, true);  // n in a row
  EXPECT_EQ(loop.safety().reason(), SafetyReason::kDeadlineOverrun);
  loop.Tick(StoodUpState(k++), c);
  EXPECT_EQ(c.mode[0], hal::DriveMode::kDamping);
  // lock-step: overruns are counted, only a very long tick latches
  ControlLoop lockstep(config_, model_);
  lockstep.Tick(StoodUpState(1), c);
  for (int i = 0; i < 3 * n; ++i) lockstep.ReportTickDuration(late, false);
  EXPECT_FALSE(lockstep.safety().latched());
  EXPECT_EQ(lockstep.stats().deadline_overruns, static_cast<std::uint64_t>(3 * n));
  // one very long tick latches on its own
  ControlLoop other(config_, model_);
  other.Tick(StoodUpState(1), c);
  other.ReportTickDuration(config_.timing.max_tick_s * 1.01, false);
  EXPECT_EQ(other.safety().reason(), SafetyReason::kDeadlineOverrun);
  EXPECT_NEAR(other.stats().max_tick_s, config_.timing.max_tick_s * 1.01, 1e-12);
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
  command::CommandTimeline commands = {{0.0, command::Behavior::kWalk, "trot", {0.3, 0.0, 0.0}}};
  ControlLoop loop(config_, model_, STRIDE_SOURCE_DIR, commands);
  ASSERT_NE(loop.locomotion(), nullptr);
  hal::JointCommand c;
  const auto takeover =
      static_cast<std::uint64_t>((config_.stand.duration_s + config_.locomotion.stand_hold_s) / 0.0025) + 2;
  std::uint64_t k = 1;
  for (; k <= takeover + 40; ++k) {  // stand-up, takeover, first plans
    loop.Tick(StoodUpState(k), c);
    loop.locomotion()->RunPlanner();
  }
  ASSERT_TRUE(loop.locomotion()->started());
  std::size_t allocations = 0, swing_ticks = 0, planner_cycles = 0;
  for (; k <= takeover + 600; ++k) {
    {
      testing::MallocCounter counter;
      loop.Tick(StoodUpState(k), c);
      allocations += counter.count();
    }
    for (int leg = 0; leg < 4; ++leg) swing_ticks += !loop.locomotion()->scheduler().stance(leg);
    planner_cycles += loop.locomotion()->RunPlanner();  // between ticks, as in lock-step
  }
  EXPECT_EQ(allocations, 0u);
  // the counted ticks really walked: legs in swing, plans arriving, WBC torques out
  EXPECT_EQ(loop.locomotion()->scheduler().mode(), gait::GaitMode::kWalk);
  EXPECT_GT(swing_ticks, 400u);
  EXPECT_GT(planner_cycles, 20u);
  EXPECT_GT(loop.locomotion()->stats().plans_received, 20u);
  EXPECT_EQ(c.mode[0], hal::DriveMode::kPdTorque);
  EXPECT_FALSE(loop.safety().latched());
}

// Live operator commands (the command socket's handover) drive the pipeline: a command
// sent during the stand-up waits for it, the commanded velocity ramps towards a live
// command, a later timeline entry overrides it, and a live `stand` stops the robot.
TEST_F(ControlLoopTest, LiveCommandsRampTimelineOverridesStandStops) {
  command::CommandChannel channel;
  const command::CommandTimeline timeline = {{0.0, command::Behavior::kStand, "trot", {}},
                                             {5.0, command::Behavior::kWalk, "trot", {0.1, 0.0, 0.0}}};
  ControlLoop loop(config_, model_, STRIDE_SOURCE_DIR, timeline, &channel);
  LocomotionController& l = *loop.locomotion();
  std::uint64_t k = 0;
  hal::JointCommand c;
  auto tick_until = [&](double t_end) {
    while (true) {
      const hal::RobotState s = StoodUpState(k + 1);
      if (s.stamp_ns * 1e-9 > t_end + 1e-9) break;
      ++k;
      loop.Tick(s, c);
      l.RunPlanner();  // walking needs fresh plans (timing.max_plan_age_s)
    }
  };
  auto send = [&](std::uint64_t seq, command::OperatorRequest r) {
    channel.commands.back() = command::LiveCommand{seq, r};
    channel.commands.Publish();
  };
  const double a = config_.locomotion.max_acceleration, dt = 0.0025;

  // during the stand-up: the command waits (the timeline's older t = 0 stand does not win)
  tick_until(1.0);
  send(1, command::OperatorRequest{true, 0, {0.3, 0.0, 0.0}});
  tick_until(2.0);
  ASSERT_FALSE(l.started());
  EXPECT_EQ(l.operator_request().walk, true);
  ASSERT_TRUE(channel.status.Acquire());
  EXPECT_EQ(channel.status.front().stage, command::ControllerStage::kStandingUp);
  EXPECT_EQ(channel.status.front().live_seq_applied, 1u);
  tick_until(3.0 + 2 * dt);
  ASSERT_TRUE(l.started());
  const double t_start = k * dt;
  EXPECT_TRUE(l.operator_request().walk);
  EXPECT_EQ(l.command_source(), command::CommandSource::kLive);

  // ramps towards 0.3 m/s at max_acceleration, then holds it
  tick_until(t_start + 0.4);
  EXPECT_NEAR(l.commanded_velocity().x(), a * 0.4, a * 2 * dt);
  EXPECT_EQ(l.scheduler().mode(), gait::GaitMode::kWalk);
  tick_until(4.99);
  EXPECT_NEAR(l.commanded_velocity().x(), 0.3, 1e-12);
  ASSERT_TRUE(channel.status.Acquire());
  const command::ControllerStatus& st = channel.status.front();
  EXPECT_EQ(st.stage, command::ControllerStage::kLocomotion);
  EXPECT_EQ(st.source, command::CommandSource::kLive);
  EXPECT_NEAR(st.velocity_ramped[0], 0.3, 1e-12);
  EXPECT_NEAR(st.request.velocity[0], 0.3, 1e-12);
  EXPECT_EQ(st.live_commands_applied, 1u);

  // the timeline entry at t = 5 s is newer than the live command: it takes over
  tick_until(5.1);
  EXPECT_EQ(l.command_source(), command::CommandSource::kTimeline);
  EXPECT_NEAR(l.operator_request().velocity[0], 0.1, 1e-12);
  EXPECT_NEAR(l.commanded_velocity().x(), 0.3 - a * 0.1, a * 2 * dt);
  tick_until(5.6);
  EXPECT_NEAR(l.commanded_velocity().x(), 0.1, 1e-12);

  // live stand: the velocity ramps to zero, the swings finish, the robot stands
  send(2, command::OperatorRequest{false, 0, {}});
  tick_until(5.7);
  EXPECT_FALSE(l.operator_request().walk);
  EXPECT_EQ(l.command_source(), command::CommandSource::kLive);
  EXPECT_LT(l.commanded_velocity().x(), 0.1);
  tick_until(7.5);
  EXPECT_EQ(l.commanded_velocity().x(), 0.0);
  EXPECT_EQ(l.scheduler().mode(), gait::GaitMode::kStand);
  EXPECT_EQ(l.live_commands_applied(), 2u);
  EXPECT_FALSE(loop.safety().latched());
}

// Ticks that pick up live commands (walk, velocity changes, a gait switch, stand) and
// publish the status for the command server do not allocate either.
TEST_F(ControlLoopTest, TicksWithLiveCommandsDoNotAllocate) {
  if (!testing::kMallocCounterAvailable) GTEST_SKIP() << "malloc is owned by the sanitizer";
  command::CommandChannel channel;
  ControlLoop loop(config_, model_, STRIDE_SOURCE_DIR, {}, &channel);
  ASSERT_NE(loop.locomotion(), nullptr);
  const int static_walk = loop.locomotion()->scheduler().FindGait("static_walk");
  ASSERT_GE(static_walk, 0);
  const std::array<command::OperatorRequest, 5> script = {
      command::OperatorRequest{true, 0, {0.3, 0.0, 0.0}}, command::OperatorRequest{true, 0, {0.2, 0.1, 0.2}},
      command::OperatorRequest{true, static_walk, {0.1, 0.0, 0.0}}, command::OperatorRequest{false, 0, {}},
      command::OperatorRequest{true, 0, {0.0, 0.0, 0.3}}};
  hal::JointCommand c;
  const auto takeover =
      static_cast<std::uint64_t>((config_.stand.duration_s + config_.locomotion.stand_hold_s) / 0.0025) + 2;
  std::uint64_t k = 1;
  for (; k <= takeover + 40; ++k) {
    loop.Tick(StoodUpState(k), c);
    loop.locomotion()->RunPlanner();
  }
  ASSERT_TRUE(loop.locomotion()->started());
  std::size_t allocations = 0, walking_ticks = 0;
  std::uint64_t seq = 0;
  for (; k <= takeover + 1000; ++k) {
    if (k % 150 == 0 && seq < script.size()) {  // the server's side, between ticks
      channel.commands.back() = command::LiveCommand{seq + 1, script[seq]};
      channel.commands.Publish();
      ++seq;
    }
    {
      testing::MallocCounter counter;
      loop.Tick(StoodUpState(k), c);
      allocations += counter.count();
    }
    walking_ticks += loop.locomotion()->scheduler().mode() != gait::GaitMode::kStand;
    channel.status.Acquire();  // the server's side reads the status
    loop.locomotion()->RunPlanner();
  }
  EXPECT_EQ(allocations, 0u);
  // the counted ticks did pick up every command and walked
  EXPECT_EQ(seq, script.size());
  EXPECT_EQ(loop.locomotion()->live_commands_applied(), script.size());
  EXPECT_EQ(channel.status.front().live_seq_applied, script.size());
  EXPECT_GT(walking_ticks, 300u);
  EXPECT_FALSE(loop.safety().latched());
}

TEST_F(ControlLoopTest, DriveStatusesAreCounted) {
  ControlLoop loop(config_, model_);
  hal::JointCommand c;
  std::uint64_t k = 1;
  for (; k <= static_cast<std::uint64_t>(config_.timing.start_grace_ticks); ++k) {
    auto s = StoodUpState(k);
    s.drive_status.fill(hal::DriveStatus::kWatchdogDamping);  // no command arrived yet
    loop.Tick(s, c);
  }
  for (int i = 0; i < 3; ++i, ++k) {
    auto s = StoodUpState(k);
    s.drive_status[2] = hal::DriveStatus::kTorqueLimited;
    loop.Tick(s, c);
  }
  for (int i = 0; i < 2; ++i, ++k) {
    auto s = StoodUpState(k);
    s.drive_status[5] = hal::DriveStatus::kCommandRejected;  // the drive damps
    loop.Tick(s, c);
  }
  loop.Tick(StoodUpState(k++), c);
  EXPECT_EQ(loop.stats().drive_damped_states_in_grace, static_cast<std::uint64_t>(config_.timing.start_grace_ticks));
  EXPECT_EQ(loop.stats().torque_limited_states, 3u);
  EXPECT_EQ(loop.stats().command_rejected_states, 2u);
  EXPECT_EQ(loop.stats().drive_damped_states, 2u);  // a rejected command is a damped drive
  EXPECT_FALSE(loop.safety().latched());
}

// the legs fold under the base: a dip shorter than the collapse time is not a collapse
TEST_F(ControlLoopTest, BaseCollapseLatchesAfterTheCollapseTime) {
  ControlLoop loop(config_, model_);
  hal::JointCommand c;
  std::uint64_t k = 1;
  const auto stood = static_cast<std::uint64_t>(config_.stand.duration_s / 0.0025) + 2;
  for (; k <= stood; ++k) loop.Tick(StoodUpState(k), c);
  EXPECT_NEAR(loop.stats().min_base_height_fraction, 1.0, 0.01);
  const auto collapse_ticks = static_cast<int>(std::lround(config_.safety.base_collapse_time_s / 0.0025));
  for (int i = 0; i < collapse_ticks / 2; ++i) loop.Tick(StandingState(k++), c);  // crouched
  loop.Tick(StoodUpState(k++), c);
  EXPECT_FALSE(loop.safety().latched()) << ToString(loop.safety().reason());
  EXPECT_LT(loop.stats().min_base_height_fraction, config_.safety.base_collapse_fraction);
  for (int i = 0; i < collapse_ticks; ++i) loop.Tick(StandingState(k++), c);  // (n - 1) periods below
  EXPECT_FALSE(loop.safety().latched());
  loop.Tick(StandingState(k++), c);
  loop.Tick(StandingState(k++), c);  // (n + 1) periods
  EXPECT_EQ(loop.safety().reason(), SafetyReason::kBaseCollapse);
  EXPECT_EQ(c.mode[0], hal::DriveMode::kDamping);
}

// walking needs fresh motion plans; standing does not
TEST_F(ControlLoopTest, WalkingOnAStalePlanLatches) {
  const command::CommandTimeline walk = {{0.0, command::Behavior::kWalk, "trot", {0.3, 0.0, 0.0}}};
  ControlLoop loop(config_, model_, STRIDE_SOURCE_DIR, walk);
  hal::JointCommand c;
  std::uint64_t k = 1;
  for (; k <= TakeoverTicks() + 400; ++k) {
    loop.Tick(StoodUpState(k), c);
    loop.locomotion()->RunPlanner();
  }
  ASSERT_EQ(loop.locomotion()->scheduler().mode(), gait::GaitMode::kWalk);
  ASSERT_FALSE(loop.safety().latched()) << ToString(loop.safety().reason());
  EXPECT_LT(loop.stats().max_plan_age_s, 0.1);  // a plan every 20 ticks
  // the planner stops delivering
  const auto bound = static_cast<int>(config_.timing.max_plan_age_s / 0.0025);
  for (int i = 0; i < bound - 25; ++i) loop.Tick(StoodUpState(k++), c);
  EXPECT_FALSE(loop.safety().latched());
  for (int i = 0; i < 30; ++i) loop.Tick(StoodUpState(k++), c);
  EXPECT_EQ(loop.safety().reason(), SafetyReason::kPlanAge);
  EXPECT_GT(loop.stats().max_plan_age_s, config_.timing.max_plan_age_s);
  EXPECT_EQ(c.mode[0], hal::DriveMode::kDamping);

  // standing in the pipeline without plans is fine
  const command::CommandTimeline stand = {{0.0, command::Behavior::kStand, "trot", {}}};
  ControlLoop standing(config_, model_, STRIDE_SOURCE_DIR, stand);
  for (k = 1; k <= TakeoverTicks() + 800; ++k) standing.Tick(StoodUpState(k), c);
  ASSERT_TRUE(standing.locomotion()->started());
  EXPECT_FALSE(standing.safety().latched()) << ToString(standing.safety().reason());
}

// A stall latches; the operator's `recover` (through the command channel) is refused while
// the robot still moves, then taken: the stand-up starts again from the sagged pose, with
// no torque step at the drives, stands the robot up and hands over to the pipeline again.
TEST_F(ControlLoopTest, StallLatchesAndRecoverStandsUpFromTheCurrentPoseWithoutATorqueJump) {
  command::CommandChannel channel;
  ControlLoop loop(config_, model_, STRIDE_SOURCE_DIR, {}, &channel);
  hal::JointCommand c;
  std::uint64_t k = 1;
  for (; k <= TakeoverTicks() + 40; ++k) {
    loop.Tick(StoodUpState(k), c);
    loop.locomotion()->RunPlanner();
  }
  ASSERT_TRUE(loop.locomotion()->started());
  k += 400;  // 1 s stall
  loop.Tick(SaggedState(k++), c);
  ASSERT_EQ(loop.safety().reason(), SafetyReason::kStateGap);
  ASSERT_TRUE(channel.status.Acquire());
  EXPECT_TRUE(channel.status.front().safety_recoverable);
  EXPECT_NE(channel.status.front().recover_blocker, nullptr);  // the state after the gap is not fresh
  for (int i = 0; i < 20; ++i) loop.Tick(SaggedState(k++), c);
  EXPECT_EQ(c.mode[0], hal::DriveMode::kDamping);  // latched: it does not resume by itself

  auto recover = [&](std::uint64_t seq, std::uint64_t requests) {
    channel.commands.back() = command::LiveCommand{seq, command::OperatorRequest{false, 0, {}}, requests};
    channel.commands.Publish();
  };
  // still sliding: refused, counted
  recover(1, 1);
  auto moving = SaggedState(k++);
  moving.qd[2] = 2.0 * config_.recovery.max_joint_velocity;
  loop.Tick(moving, c);
  EXPECT_TRUE(loop.safety().latched());
  EXPECT_EQ(loop.safety().counters().recoveries_refused, 1u);
  loop.Tick(SaggedState(k++), c);
  ASSERT_TRUE(channel.status.Acquire());
  EXPECT_EQ(channel.status.front().recover_blocker, nullptr);

  // at rest: taken
  recover(2, 2);
  const hal::RobotState sagged = SaggedState(k);
  double previous = 0.0;  // the drives damped a joint at rest: no torque
  double largest_step = 0.0;
  for (int i = 0; i < 80; ++i) {
    const hal::RobotState s = SaggedState(k++);
    loop.Tick(s, c);
    ASSERT_FALSE(loop.safety().latched()) << i;
    if (i == 0) {
      for (int j = 0; j < hal::kNumJoints; ++j) EXPECT_NEAR(c.q_des[j], sagged.q[j], 1e-9) << j;
    }
    for (int j = 0; j < hal::kNumJoints; ++j) {
      ASSERT_EQ(c.mode[j], hal::DriveMode::kPdTorque);
      const double tau = DriveTorque(c, s, j);
      if (j == 2) {
        largest_step = std::max(largest_step, std::abs(tau - previous));
        previous = tau;
      }
      EXPECT_LE(std::abs(tau), 0.5 + 0.25 * i) << "tick " << i << " joint " << j;
    }
  }
  EXPECT_LT(largest_step, 0.3);  // N m per tick on the knee
  EXPECT_EQ(loop.safety().counters().recoveries, 1u);
  EXPECT_TRUE(loop.standing_up());
  // the robot follows the stand-up (tracks q* perfectly, the base rises with it); it ends
  // in the stand pose and the pipeline takes over after stand_hold_s
  const auto stand = model_.KeyframeJoints("stand");
  const double h = model_.KeyframeBaseHeight("stand");
  const auto stand_ticks = static_cast<std::uint64_t>(config_.stand.duration_s / 0.0025);
  for (std::uint64_t i = 80; i < TakeoverTicks(); ++i) {  // ticks since the recovery
    hal::RobotState s = SaggedState(k++);
    for (int j = 0; j < hal::kNumJoints; ++j) s.q[j] = c.q_des[j];
    s.truth.p_world_base[2] = 0.40 + (h - 0.40) * std::min(1.0, static_cast<double>(i) / stand_ticks);
    loop.Tick(s, c);
    loop.locomotion()->RunPlanner();
    if (i == stand_ticks + 10) {
      ASSERT_TRUE(loop.standing_up());
      for (int j = 0; j < hal::kNumJoints; ++j) EXPECT_NEAR(c.q_des[j], stand[j], 1e-6) << j;
    }
  }
  EXPECT_FALSE(loop.safety().latched()) << ToString(loop.safety().reason());
  EXPECT_FALSE(loop.standing_up());
  ASSERT_TRUE(channel.status.Acquire());
  EXPECT_EQ(channel.status.front().stage, command::ControllerStage::kLocomotion);
  EXPECT_EQ(channel.status.front().recoveries, 1u);
  EXPECT_FALSE(loop.locomotion()->operator_request().walk);  // it waits for a walk
}

// NaN in our own command is a bug: `recover` does not end that latch
TEST_F(ControlLoopTest, RecoverIsRefusedForANonRecoverableReason) {
  ControlLoop loop(config_, model_);
  hal::JointCommand c;
  loop.Tick(StoodUpState(1), c);
  loop.ReportStaleState();
  loop.Tick(StoodUpState(2), c);
  ASSERT_EQ(loop.safety().reason(), SafetyReason::kStaleState);
  ControlLoop nan_loop(config_, model_);
  auto s = StoodUpState(1);
  s.qd[3] = NAN;
  nan_loop.Tick(s, c);
  ASSERT_EQ(nan_loop.safety().reason(), SafetyReason::kNonFiniteState);
  nan_loop.RequestRecover();
  nan_loop.Tick(StoodUpState(2), c);
  EXPECT_TRUE(nan_loop.safety().latched());
  EXPECT_EQ(c.mode[0], hal::DriveMode::kDamping);
  EXPECT_EQ(nan_loop.safety().counters().recoveries_refused, 1u);
  // a stale state (recoverable) with a sane state is taken
  loop.RequestRecover();
  loop.Tick(StoodUpState(3), c);
  EXPECT_FALSE(loop.safety().latched());
  EXPECT_EQ(c.mode[0], hal::DriveMode::kPdTorque);
}

// --hold-damped (the systemd unit): every drive damps, the pipeline never starts, until
// the operator's recover; then the stand-up from the measured pose; a real trip during the
// hold replaces it as the reason (a NaN is then not recoverable)
TEST_F(ControlLoopTest, HoldDampedDampsUntilRecoverThenStandsUp) {
  command::CommandChannel channel;
  ControlLoop loop(config_, model_, STRIDE_SOURCE_DIR, {}, &channel);
  loop.HoldDamped();
  hal::JointCommand c;
  std::uint64_t k = 1;
  for (; k <= TakeoverTicks() + 40; ++k) {
    loop.Tick(StandingState(k), c);
    for (int j = 0; j < hal::kNumJoints; ++j) ASSERT_EQ(c.mode[j], hal::DriveMode::kDamping) << k;
  }
  EXPECT_EQ(loop.safety().reason(), SafetyReason::kOperatorHold);
  EXPECT_EQ(loop.safety().counters().trips, 0u);
  ASSERT_NE(loop.locomotion(), nullptr);
  EXPECT_FALSE(loop.locomotion()->started());
  ASSERT_TRUE(channel.status.Acquire());
  EXPECT_TRUE(channel.status.front().safety_recoverable);

  loop.RequestRecover();
  const hal::RobotState lying = StandingState(k);
  loop.Tick(StandingState(k++), c);
  EXPECT_FALSE(loop.safety().latched());
  for (int j = 0; j < hal::kNumJoints; ++j) {
    EXPECT_EQ(c.mode[j], hal::DriveMode::kPdTorque);
    EXPECT_NEAR(c.q_des[j], lying.q[j], 1e-9) << j;
  }
  EXPECT_TRUE(loop.standing_up());
  EXPECT_EQ(loop.safety().counters().recoveries, 1u);

  ControlLoop poisoned(config_, model_, STRIDE_SOURCE_DIR, {}, nullptr);
  poisoned.HoldDamped();
  auto s = StandingState(1);
  s.qd[3] = NAN;
  poisoned.Tick(s, c);
  EXPECT_EQ(poisoned.safety().reason(), SafetyReason::kNonFiniteState);
  poisoned.RequestRecover();
  poisoned.Tick(StandingState(2), c);
  EXPECT_TRUE(poisoned.safety().latched());
}

// the recovery and the new rules' paths in the tick allocate nothing
TEST_F(ControlLoopTest, RecoveryTicksDoNotAllocate) {
  if (!testing::kMallocCounterAvailable) GTEST_SKIP() << "malloc is owned by the sanitizer";
  command::CommandChannel channel;
  ControlLoop loop(config_, model_, STRIDE_SOURCE_DIR, {}, &channel);
  hal::JointCommand c;
  std::uint64_t k = 1;
  for (; k <= 50; ++k) loop.Tick(StoodUpState(k), c);
  std::size_t allocations = 0;
  {
    testing::MallocCounter counter;
    k += 400;
    loop.Tick(SaggedState(k++), c);  // state gap: latched
    for (int i = 0; i < 10; ++i) loop.Tick(SaggedState(k++), c);
    channel.commands.back() = command::LiveCommand{1, command::OperatorRequest{false, 0, {}}, 1};
    channel.commands.Publish();
    for (int i = 0; i < 100; ++i) {
      loop.Tick(SaggedState(k++), c);
      channel.status.Acquire();
    }
    allocations = counter.count();
  }
  EXPECT_EQ(allocations, 0u);
  EXPECT_EQ(loop.safety().counters().recoveries, 1u);
  EXPECT_FALSE(loop.safety().latched());
}

}  // namespace
}  // namespace stride::app
