// The controller's run loop against a fake HAL backend: what it reads and writes, how
// each run ends (shutdown, stale state, stop request), that the real-time path does not
// allocate, and the summary it leaves.
#include "app/controller_runtime.h"

#include <gtest/gtest.h>

#include <time.h>
#include <array>

#include <Eigen/Geometry>
#include <cmath>
#include <csignal>
#include <cstring>
#include <filesystem>
#include <vector>

#include "app/map_terrain_query.h"
#include "app/realtime.h"
#include "common/json_file.h"
#include "test_support/ground_camera.h"
#include "test_support/malloc_counter.h"
#include "test_support/test_paths.h"

namespace stride::app {
namespace {

namespace ground_camera = ::stride::testing::ground_camera;

using ground_camera::FlatGroundDepth;
using ground_camera::FrontCameraHeader;

// Scripted backend: hands out `states` consecutive states of a robot held in the stand
// pose (400 Hz stamps), then shuts down or times out; records every command. Set
// `stop_after` to raise *stop once that many states were read; `depth_every` > 0 hands
// out a depth frame of flat ground after every that many states. With `motion` the base
// (the truth the ground-truth estimator copies) heaves and pitches, and each depth frame
// is exposed `motion.depth_latency` states before the state it arrives with (rendered
// from the base pose of its exposure, stamped with it). Allocates nothing after
// construction.
class FakeRobot final : public hal::RobotInterface {
 public:
  enum class End { kShutdown, kTimeout, kError };
  FakeRobot(const model::RobotModel& model, std::uint64_t states, End end, bool lockstep = true, int depth_every = 0)
      : states_(states),
        end_(end),
        lockstep_(lockstep),
        depth_every_(depth_every),
        q_stand_(model.KeyframeJoints("stand")),
        base_height_(model.KeyframeBaseHeight("stand")) {
    if (depth_every_ > 0) {
      depth_header_ = FrontCameraHeader();
      depth_ = FlatGroundDepth(depth_header_, base_height_);
    }
    read_calls_ns.reserve(states + 1);
    read_returns_ns.reserve(states + 1);
  }

  hal::HalStatus ReadState(hal::RobotState& state, std::int64_t timeout_ns) override {
    if (read_calls_ns.size() < read_calls_ns.capacity()) read_calls_ns.push_back(hal::MonotonicNowNs());
    if (reads == 0 && first_timeout_ns == 0) first_timeout_ns = timeout_ns;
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
    if (motion.moving) {
      const Eigen::Vector3d p = BasePosition(reads);
      const Eigen::Quaterniond q = BaseOrientation(reads);
      state.truth.p_world_base = {p.x(), p.y(), p.z()};
      state.truth.quat_world_base = {q.w(), q.x(), q.y(), q.z()};
    }
    if (read_returns_ns.size() < read_returns_ns.capacity()) read_returns_ns.push_back(hal::MonotonicNowNs());
    return hal::HalStatus::kOk;
  }
  void WriteCommand(const hal::JointCommand& command) override {
    ++writes;
    if (command.state_sequence != reads && command.mode[0] != hal::DriveMode::kDamping) ++answers_wrong_state;
    last = command;
  }
  bool ReadDepthFrame(hal::DepthFrameHeader& header, float* pixels) override {
    if (depth_every_ <= 0 || reads == 0 || reads % depth_every_ != 0 || reads == last_depth_read_) return false;
    last_depth_read_ = reads;
    header = depth_header_;
    header.sequence = ++depth_frames;
    header.stamp_ns = static_cast<std::int64_t>(reads) * 2500000;
    if (motion.moving) {
      const std::uint64_t exposure = reads - std::min<std::uint64_t>(reads, motion.depth_latency);
      header.stamp_ns = static_cast<std::int64_t>(exposure) * 2500000;
      ground_camera::RenderGroundDepth(header, BasePosition(exposure), BaseOrientation(exposure), 0.0, pixels);
      return true;
    }
    std::memcpy(pixels, depth_.data(), depth_.size() * sizeof(float));
    return true;
  }
  // the last frame handed out, once more (for comparisons)
  bool ReadDepthFrameAgain(hal::DepthFrameHeader& header, float* pixels) {
    if (last_depth_read_ == 0) return false;
    const std::uint64_t now = reads;
    reads = last_depth_read_;
    last_depth_read_ = 0;
    --depth_frames;
    const bool ok = ReadDepthFrame(header, pixels);
    reads = now;
    return ok;
  }
  struct Motion {
    bool moving = false;
    double heave_m = 0.04, heave_hz = 1.5;    // base height oscillation
    double pitch_rad = 0.08, pitch_hz = 1.0;  // pitch oscillation
    std::uint64_t depth_latency = 0;          // states between a frame's exposure and its arrival
  };
  Motion motion;
  Eigen::Vector3d BasePosition(std::uint64_t k) const {
    const double t = static_cast<double>(k) * 2.5e-3;
    return {0.0, 0.0, base_height_ + motion.heave_m * std::sin(2 * M_PI * motion.heave_hz * t)};
  }
  Eigen::Quaterniond BaseOrientation(std::uint64_t k) const {
    const double t = static_cast<double>(k) * 2.5e-3;
    return Eigen::Quaterniond(
        Eigen::AngleAxisd(motion.pitch_rad * std::sin(2 * M_PI * motion.pitch_hz * t), Eigen::Vector3d::UnitY()));
  }
  std::uint64_t depth_frames_dropped() const override { return 0; }
  bool is_lockstep() const override { return lockstep_; }
  const char* name() const override { return "fake"; }

  std::uint64_t reads = 0, writes = 0, answers_wrong_state = 0, stop_after = 0, depth_frames = 0;
  std::int64_t first_timeout_ns = 0;  // the timeout of the first read
  std::int64_t last_timeout_ns = 0;
  std::vector<std::int64_t> read_calls_ns, read_returns_ns;  // MonotonicNowNs at each ReadState's call / state
  volatile std::sig_atomic_t* stop = nullptr;
  hal::JointCommand last;

 private:
  std::uint64_t states_;
  End end_;
  bool lockstep_;
  int depth_every_;
  model::Vector12 q_stand_;
  double base_height_;
  hal::DepthFrameHeader depth_header_;
  std::vector<float> depth_;
  std::uint64_t last_depth_read_ = 0;
};

class ControllerRuntimeTest : public ::testing::Test {
 protected:
  ControllerRuntimeTest()
      : config_(LoadControllerConfig(testing::SourcePath("config/controller/ground_truth.yaml"))),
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

// The first state waits as long as a peer may take to come up (connect_timeout_s, 30 s:
// stride-sim builds its scene and renders a depth frame first), every later one
// state_timeout_s (1 s); a first state that never comes is a stale state too.
TEST_F(ControllerRuntimeTest, TheFirstStateMayTakeAsLongAsTheConnection) {
  ASSERT_GT(config_.hal.connect_timeout_s, config_.hal.state_timeout_s);
  {
    ControllerRuntime runtime(config_, model_, STRIDE_SOURCE_DIR, {}, nullptr);
    FakeRobot robot(model_, 5, FakeRobot::End::kShutdown);
    runtime.Run(robot, nullptr);
    EXPECT_EQ(robot.first_timeout_ns, static_cast<std::int64_t>(config_.hal.connect_timeout_s * 1e9));
    EXPECT_EQ(robot.last_timeout_ns, static_cast<std::int64_t>(config_.hal.state_timeout_s * 1e9));
  }
  ControllerRuntime runtime(config_, model_, STRIDE_SOURCE_DIR, {}, nullptr);
  FakeRobot robot(model_, 0, FakeRobot::End::kTimeout);
  EXPECT_EQ(runtime.Run(robot, nullptr).end, RunEnd::kStaleState);
  EXPECT_EQ(robot.first_timeout_ns, static_cast<std::int64_t>(config_.hal.connect_timeout_s * 1e9));
  EXPECT_EQ(robot.writes, 1u);  // the damping command only
  EXPECT_EQ(robot.last.mode[0], hal::DriveMode::kDamping);
  EXPECT_TRUE(runtime.loop().safety().latched());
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
  const auto takeover =
      static_cast<std::uint64_t>((config_.stand.duration_s + config_.locomotion.stand_hold_s) / 0.0025) + 200;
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
  const auto takeover =
      static_cast<std::uint64_t>((config_.stand.duration_s + config_.locomotion.stand_hold_s) / 0.0025);
  FakeRobot robot(model_, takeover + 400, FakeRobot::End::kShutdown);
  runtime.Run(robot, nullptr);
  const auto cycles = runtime.loop().locomotion()->planner_stats().cycles;
  const auto every = static_cast<std::uint64_t>(config_.locomotion.replan_every_n_ticks);
  EXPECT_GE(cycles, 400 / every - 2);
  EXPECT_LE(cycles, 400 / every + 2);
  EXPECT_EQ(runtime.loop().locomotion()->stats().plans_received, cycles);
}

// lock-step: each n-th fused frame is processed and published as a snapshot in the
// control thread; the planner's and the control thread's readers both get it
TEST_F(ControllerRuntimeTest, LockStepPublishesASnapshotAfterEachProcessing) {
  ControllerRuntime runtime(config_, model_, STRIDE_SOURCE_DIR, {}, nullptr);
  const int every = config_.perception.process_every_n_frames;
  FakeRobot robot(model_, 6 * 3 * every + 2, FakeRobot::End::kShutdown, /*lockstep=*/true, /*depth_every=*/6);
  EXPECT_EQ(runtime.maps().planner().Acquire(), nullptr);
  runtime.Run(robot, nullptr);
  runtime.Finish();
  ASSERT_EQ(robot.depth_frames, static_cast<std::uint64_t>(3 * every));
  EXPECT_EQ(runtime.perception().stats().frames_fused, robot.depth_frames);
  EXPECT_EQ(runtime.perception().stats().frames_processed, 3u);
  const PerceptionWorkerStats& worker = runtime.perception_worker_stats();
  EXPECT_EQ(worker.snapshots_published, 3u);
  EXPECT_EQ(worker.frames_dropped_busy, 0u);
  EXPECT_EQ(worker.frame_to_snapshot_ms.size(), 3u);
  const MapSnapshot* s = runtime.maps().planner().Acquire();
  ASSERT_NE(s, nullptr);
  EXPECT_EQ(s->sequence, 3u);
  // the stamp of the frame that triggered the third processing
  EXPECT_DOUBLE_EQ(s->map_stamp_s, 6.0 * 3 * every * 2.5e-3);
  EXPECT_EQ(s->status.observed, runtime.perception().last_process_status().observed);
  EXPECT_GT(s->status.observed, 1000);
  const MapSnapshot* c = runtime.maps().control().Acquire();
  ASSERT_NE(c, nullptr);
  EXPECT_EQ(c->sequence, 3u);
  // the snapshot is the processor's map: flat ground at z = 0 one metre ahead
  const foothold::TerrainSample ground = MapTerrainQuery(*s).Sample({1.0, 0.0});
  ASSERT_TRUE(ground.known);
  EXPECT_NEAR(ground.height_m, 0.0, 0.01);
  EXPECT_TRUE(ground.safe);
  EXPECT_GT(ground.normal.z(), 0.999);
}

// a frame arrives 40 ms after its exposure while the base heaves and pitches: the
// runtime fuses it at the estimate of its exposure stamp (the control loop's estimate
// history), so the ground comes out flat; fused at the estimate of its arrival (what the
// runtime used to do) it is centimetres off
TEST_F(ControllerRuntimeTest, DepthFramesAreFusedAtTheEstimateOfTheirExposure) {
  ControllerRuntime runtime(config_, model_, STRIDE_SOURCE_DIR, {}, nullptr);
  FakeRobot robot(model_, 400, FakeRobot::End::kShutdown, /*lockstep=*/true, /*depth_every=*/10);
  robot.motion.moving = true;
  robot.motion.depth_latency = 16;
  runtime.Run(robot, nullptr);
  runtime.Finish();
  // the first frame (state 10) was exposed before the first estimate: no pose, dropped
  EXPECT_EQ(runtime.report().depth_frames_without_estimate, 1u);
  EXPECT_EQ(runtime.report().depth_frames_ahead_of_estimate, 0u);
  EXPECT_EQ(runtime.perception().stats().frames_fused, robot.depth_frames - 1);
  EXPECT_EQ(runtime.report().depth_frames_late, robot.depth_frames);
  const perception::ElevationMap& map = runtime.perception().map();
  double max_error = 0.0;
  int cells = 0;
  for (int kx = map.min_index_x(); kx < map.min_index_x() + map.size_x(); ++kx) {
    for (int ky = map.min_index_y(); ky < map.min_index_y() + map.size_y(); ++ky) {
      if (!map.IsValid(kx, ky)) continue;
      max_error = std::max<double>(max_error, std::abs(map.Height(kx, ky)));
      ++cells;
    }
  }
  EXPECT_GT(cells, 2000);
  EXPECT_LT(max_error, 3e-3);
  // the last frame at the estimate of its arrival instead
  PerceptionPipeline arrival(perception::LoadPerceptionConfigFile(testing::SourcePath(config_.perception.config)), 1,
                             config_.perception.map_forward_offset_m, model_);
  DepthJob job;
  job.pixels.assign(hal::kMaxDepthPixels, 0.0f);
  ASSERT_TRUE(robot.ReadDepthFrameAgain(job.header, job.pixels.data()));
  ASSERT_EQ(runtime.loop().estimate_history().At(runtime.loop().estimate_history().newest_stamp_ns(), job.estimate),
            estimation::HistoryLookup::kInterpolated);
  arrival.OnDepthFrame(job.header, job.pixels.data(), job.estimate);
  double mean_error = 0.0;
  cells = 0;
  const perception::ElevationMap& wrong = arrival.map();
  for (int kx = wrong.min_index_x(); kx < wrong.min_index_x() + wrong.size_x(); ++kx) {
    for (int ky = wrong.min_index_y(); ky < wrong.min_index_y() + wrong.size_y(); ++ky) {
      if (!wrong.IsValid(kx, ky)) continue;
      mean_error += std::abs(wrong.Height(kx, ky));
      ++cells;
    }
  }
  ASSERT_GT(cells, 2000);
  EXPECT_GT(mean_error / cells, 0.01);
}

// the locomotion controller gets the map readers unless the run is blind
TEST_F(ControllerRuntimeTest, TheWalkingControllerPlansOnTheMapUnlessBlind) {
  const command::CommandTimeline timeline = {{0.0, command::Behavior::kWalk, "trot", {0.2, 0.0, 0.0}}};
  ControllerRuntime seeing(config_, model_, STRIDE_SOURCE_DIR, timeline, nullptr);
  EXPECT_EQ(seeing.loop().locomotion()->control_map(), &seeing.maps().control());
  ControllerConfig blind_config = config_;
  blind_config.perception.use_map = false;
  ControllerRuntime blind(blind_config, model_, STRIDE_SOURCE_DIR, timeline, nullptr);
  EXPECT_EQ(blind.loop().locomotion()->control_map(), nullptr);
}

// real time: depth frames go to the perception thread; the control thread reads them
// into the preallocated slot and hands them over without allocating
TEST_F(ControllerRuntimeTest, RealTimeDepthFramesDoNotAllocateInTheControlThread) {
  if (!testing::kMallocCounterAvailable) GTEST_SKIP() << "malloc is owned by the sanitizer";
  const command::CommandTimeline timeline = {{0.0, command::Behavior::kWalk, "trot", {0.2, 0.0, 0.0}}};
  // a frame with every state, each processed: fusion and processing (about 1.3 + 1.9 ms
  // of CPU, results/reference/perception_bench.md) take longer than the 2.5 ms period
  ControllerConfig config = config_;
  config.perception.process_every_n_frames = 1;
  ControllerRuntime runtime(config, model_, STRIDE_SOURCE_DIR, timeline, nullptr);
  const auto takeover =
      static_cast<std::uint64_t>((config_.stand.duration_s + config_.locomotion.stand_hold_s) / 0.0025) + 200;
  FakeRobot warm_up(model_, takeover, FakeRobot::End::kShutdown, /*lockstep=*/false, /*depth_every=*/1);
  runtime.Run(warm_up, nullptr);
  ASSERT_TRUE(runtime.loop().locomotion()->started());
  FakeRobot continued(model_, takeover + 800, FakeRobot::End::kShutdown, /*lockstep=*/false, /*depth_every=*/1);
  continued.reads = takeover;
  std::size_t allocations = 0;
  {
    testing::MallocCounter counter;
    runtime.Run(continued, nullptr);
    allocations = counter.count();
  }
  runtime.Finish();
  EXPECT_EQ(allocations, 0u);
  EXPECT_EQ(continued.writes, 801u);  // 800 answers and the damping command at the shutdown
  EXPECT_EQ(continued.depth_frames, 800u);
  const PerceptionWorkerStats& worker = runtime.perception_worker_stats();
  EXPECT_EQ(worker.frames_submitted, warm_up.depth_frames + continued.depth_frames);
  EXPECT_EQ(worker.frames_taken + worker.frames_dropped_busy, worker.frames_submitted);
  EXPECT_EQ(runtime.perception().stats().frames_fused, worker.frames_taken);
  EXPECT_GT(worker.snapshots_published, 0u);
  EXPECT_EQ(runtime.maps().published(), worker.snapshots_published);
  // a frame every 2.5 ms: faster than fusion and processing, some are dropped
  EXPECT_GT(worker.frames_dropped_busy, 0u);
  const auto dir = std::filesystem::temp_directory_path() / "stride_runtime_rt_perception";
  std::filesystem::remove_all(dir);
  runtime.WriteSummary(dir.string(), continued, {});
  nlohmann::json j = common::ReadJsonFile((dir / "controller_summary.json").string());
  EXPECT_EQ(j["depth_frames_dropped_busy"].get<std::uint64_t>(), worker.frames_dropped_busy);
  EXPECT_EQ(j["map_snapshots_published"].get<std::uint64_t>(), worker.snapshots_published);
  EXPECT_GT(j["map_frame_to_snapshot_max_ms"].get<double>(), 0.0);
  std::filesystem::remove_all(dir);
}

// real time: the loop's own clock paces it on an absolute grid a quarter period after the
// second state; period and latency go into the report, the summary and the status channel
TEST_F(ControllerRuntimeTest, RealTimeLoopIsPacedByTheClockAndReportsItsTiming) {
  command::CommandChannel channel;
  ControllerRuntime runtime(config_, model_, STRIDE_SOURCE_DIR, {}, &channel);
  FakeRobot robot(model_, 200, FakeRobot::End::kShutdown, /*lockstep=*/false);
  const RunReport& report = runtime.Run(robot, nullptr);
  runtime.Finish();
  ASSERT_EQ(robot.reads, 200u);
  const std::int64_t period = std::llround(1e9 / config_.control_rate_hz);
  // the k-th ReadState (k >= 2) waits for its slot: never before second state + P/4 + (k - 1) P
  // (skipped slots only make it later); nothing bursts to catch up
  const std::int64_t second_state = robot.read_returns_ns[1];
  for (std::size_t k = 2; k < robot.read_calls_ns.size(); ++k) {
    ASSERT_GE(robot.read_calls_ns[k] - second_state, period / 4 + static_cast<std::int64_t>(k - 1) * period)
        << "ReadState " << k << " came before its slot";
  }
  const TickTiming& timing = report.timing;
  EXPECT_TRUE(timing.clock_paced);
  EXPECT_EQ(timing.latency_us.count(), 198u) << "every tick from the third on has a slot";
  EXPECT_EQ(timing.period_us.count(), 197u) << "periods between paced ticks";
  EXPECT_EQ(timing.read_us.count(), 200u);
  EXPECT_GE(timing.latency_us.min_us(), 0.0);
  EXPECT_GE(timing.period_us.min_us(), 0.0);
  EXPECT_GE(timing.read_us.min_us(), 200.0) << "the fake's ReadState sleeps 0.2 ms";
  const common::DurationSummary p = timing.period_us.Summary();
  EXPECT_LE(p.median_us, p.p99_us);
  EXPECT_LE(p.p99_us, p.max_us);
  // the status channel has the same numbers
  ASSERT_TRUE(channel.timing.Acquire());
  const command::TickTimingStatus& status = channel.timing.front();
  EXPECT_TRUE(status.clock_paced);
  EXPECT_EQ(status.period.count, 197u);
  EXPECT_EQ(status.latency.count, 198u);
  EXPECT_EQ(status.period.p99_us, p.p99_us);
  EXPECT_STREQ(status.policy, PolicyName(sched_getscheduler(0)));
  EXPECT_NE(status.cpus, 0u);

  const auto dir = std::filesystem::temp_directory_path() / "stride_runtime_timing";
  std::filesystem::remove_all(dir);
  runtime.WriteSummary(dir.string(), robot, {});
  nlohmann::json j = common::ReadJsonFile((dir / "controller_summary.json").string());
  EXPECT_EQ(j["tick_pacing"].get<std::string>(), "clock");
  for (const char* key : {"tick_period_us", "tick_latency_us", "tick_read_us"}) {
    for (const char* stat : {"count", "median", "p99", "max"}) EXPECT_TRUE(j[key].contains(stat)) << key << stat;
  }
  EXPECT_EQ(j["tick_period_us"]["count"].get<int>(), 197);
  EXPECT_EQ(j["tick_period_us"]["max"].get<double>(), p.max_us);
  EXPECT_EQ(j["pacing_overruns"].get<std::uint64_t>(), timing.pacing_overruns);
  EXPECT_EQ(j["control_thread"]["policy"].get<std::string>(), PolicyName(sched_getscheduler(0)));
  EXPECT_FALSE(j["control_thread"]["cpus"].empty());
  EXPECT_GE(j["locked_memory_kib"].get<long>(), 0);
  std::filesystem::remove_all(dir);
}

// lock-step: the states pace the loop; the periods are counted, there is no slot
TEST_F(ControllerRuntimeTest, LockStepLoopIsPacedByTheStates) {
  ControllerRuntime runtime(config_, model_, STRIDE_SOURCE_DIR, {}, nullptr);
  FakeRobot robot(model_, 100, FakeRobot::End::kShutdown);
  const RunReport& report = runtime.Run(robot, nullptr);
  EXPECT_FALSE(report.timing.clock_paced);
  EXPECT_EQ(report.timing.period_us.count(), 99u);
  EXPECT_EQ(report.timing.latency_us.count(), 0u);
  EXPECT_EQ(report.timing.read_us.count(), 100u);
  EXPECT_EQ(report.timing.pacing_overruns, 0u);
  const auto dir = std::filesystem::temp_directory_path() / "stride_runtime_lockstep_timing";
  std::filesystem::remove_all(dir);
  runtime.WriteSummary(dir.string(), robot, {});
  nlohmann::json j = common::ReadJsonFile((dir / "controller_summary.json").string());
  EXPECT_EQ(j["tick_pacing"].get<std::string>(), "state");
  EXPECT_EQ(j["tick_latency_us"]["count"].get<int>(), 0);
  std::filesystem::remove_all(dir);
}

// a stalled backend (one ReadState 3 periods long): the slots it covered are skipped and
// counted, the loop goes on on the same grid (the next wake-up is the fourth slot)
TEST_F(ControllerRuntimeTest, RealTimeStallSkipsTheSlotsItCovered) {
  class StallingRobot final : public hal::RobotInterface {
   public:
    explicit StallingRobot(FakeRobot& inner) : inner_(inner) {}
    hal::HalStatus ReadState(hal::RobotState& state, std::int64_t timeout_ns) override {
      if (inner_.reads == 50) {
        const timespec stall{0, 7500000};
        nanosleep(&stall, nullptr);
      }
      return inner_.ReadState(state, timeout_ns);
    }
    void WriteCommand(const hal::JointCommand& command) override { inner_.WriteCommand(command); }
    bool ReadDepthFrame(hal::DepthFrameHeader& h, float* p) override { return inner_.ReadDepthFrame(h, p); }
    std::uint64_t depth_frames_dropped() const override { return 0; }
    bool is_lockstep() const override { return false; }
    const char* name() const override { return "stalling"; }

   private:
    FakeRobot& inner_;
  };
  ControllerRuntime runtime(config_, model_, STRIDE_SOURCE_DIR, {}, nullptr);
  FakeRobot inner(model_, 100, FakeRobot::End::kShutdown, /*lockstep=*/false);
  StallingRobot robot(inner);
  const RunReport& report = runtime.Run(robot, nullptr);
  runtime.Finish();
  EXPECT_GE(report.timing.pacing_overruns, 3u) << "a 7.5 ms stall covers three 2.5 ms slots";
  EXPECT_GE(report.timing.read_us.max_us(), 7500.0);
  // the wake-ups around it are four slots apart (less the earlier one's wake-up latency)
  EXPECT_GE(report.timing.period_us.max_us(), 4 * 2500.0 - report.timing.latency_us.max_us());
  EXPECT_EQ(inner.reads, 100u);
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
  EXPECT_TRUE(j["safety_recoverable"].get<bool>());
  // the safety layer's counters, every reason's trips, the drives' statuses
  for (const char* key : {"velocity_clamps", "gain_clamps", "pd_torque_scalings", "recoveries", "recoveries_refused",
                          "drive_damped_states", "drive_damped_states_in_grace", "command_rejected_states",
                          "torque_limited_states", "max_plan_age_s", "min_base_height_fraction"}) {
    EXPECT_TRUE(j.contains(key)) << key;
  }
  EXPECT_EQ(j["safety_trips_by_reason"]["stale_state"].get<int>(), 1);
  EXPECT_EQ(j["safety_trips_by_reason"]["base_collapse"].get<int>(), 0);
  EXPECT_EQ(j["safety_trips_by_reason"].size(), static_cast<size_t>(kNumSafetyReasons - 1));
  EXPECT_TRUE(j["min_base_height_fraction"].is_null());  // 50 ticks: still standing up
  EXPECT_FALSE(j.contains("wbc_solves"));                // no locomotion pipeline: no locomotion keys
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace stride::app
