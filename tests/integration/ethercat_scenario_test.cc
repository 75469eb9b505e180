// `stride run --hal ethercat` end to end: stride-sim serves the robot as emulated
// EtherCAT slaves with MuJoCo behind them on one end of a veth pair in a private network
// namespace, stride-controller's master drives them from the other, and the run is
// scored from the simulator's logs like any other. A stand and a trot pass the criteria
// they pass over shared memory, two lock-step runs give the same sim_log.csv byte for
// byte, and the depth frames reach the map over the side channel. Needs root
// (CAP_SYS_ADMIN, CAP_NET_ADMIN, CAP_NET_RAW): skipped with the reason otherwise; the
// refusal of a ground-truth config needs nothing.
#include <gtest/gtest.h>
#include <net/if.h>

#include <filesystem>

#include "common/json_file.h"
#include "test_support/scenario_files.h"
#include "test_support/test_paths.h"
#include "tools/runner/metrics.h"
#include "tools/runner/private_network.h"
#include "tools/runner/scenario_runner.h"

namespace stride::runner {
namespace {

#define SKIP_WITHOUT_PRIVATE_NETWORK()                                             \
  do {                                                                             \
    if (const std::string why = PrivateNetworkUnavailableReason(); !why.empty()) { \
      GTEST_SKIP() << "stride run --hal ethercat " << why;                         \
    }                                                                              \
  } while (0)

RunOptions Options(const std::string& dir, const std::string& run, const std::string& hal) {
  RunOptions o = testing::BuildRunOptions(dir + "/results", run);
  o.hal = hal;
  return o;
}

// runs `scenario` over `hal`; every criterion must hold and neither process complain
Metrics RunAndExpectPass(const scenario::Scenario& sc, const RunOptions& o, RunOutcome* out = nullptr) {
  const RunOutcome outcome = RunScenario(sc, o);
  const Metrics m = ComputeMetrics(sc, outcome);
  for (const auto& c : m.checks) {
    EXPECT_TRUE(c.passed) << o.hal << ": " << c.name << " = " << c.value << " (limit " << c.limit << ")";
  }
  EXPECT_TRUE(m.passed) << o.hal << ": " << outcome.problem;
  EXPECT_TRUE(outcome.problem.empty()) << outcome.problem;
  if (out) *out = outcome;
  return m;
}

// what the EtherCAT run's own accounts say about the bus
void ExpectCleanBus(const RunOutcome& outcome) {
  const nlohmann::json sim = common::ReadJsonFile(outcome.run_dir + "/sim_summary.json");
  EXPECT_EQ(sim["transport"], "ethercat");
  EXPECT_EQ(sim["status"], "completed");
  EXPECT_EQ(sim["watchdog_trips"].get<int>(), 0);
  EXPECT_EQ(sim["link_errors"].get<int>(), 0);
  // every period was one cyclic frame; the bring-up's register frames came on top
  EXPECT_EQ(sim["commands"].get<std::uint64_t>(), sim["periods"].get<std::uint64_t>());
  EXPECT_GT(sim["frames"].get<std::uint64_t>(), sim["periods"].get<std::uint64_t>() + 100);
  const nlohmann::json c = common::ReadJsonFile(outcome.run_dir + "/controller_summary.json");
  EXPECT_EQ(c["exit_reason"], "robot_shutdown") << "the session end came over the side channel";
  EXPECT_EQ(c["hal_link_errors"].get<int>(), 0);
  EXPECT_EQ(c["stamp_jumps"].get<int>(), 0) << "the stamps are the simulated time, one period apart";
  const nlohmann::json run = common::ReadJsonFile(outcome.run_dir + "/run.json");
  EXPECT_EQ(run["hal"], "ethercat");
  const std::string log = testing::ReadFile(outcome.run_dir + "/controller.log");
  EXPECT_NE(log.find("stride-controller: ethercat: cycles"), std::string::npos) << log;
}

TEST(EthercatScenario, StandPassesOverEthercat) {
  SKIP_WITHOUT_PRIVATE_NETWORK();
  const std::string dir = testing::ScratchDir();
  const auto sc = scenario::LoadScenario(testing::WriteScenarioVariant(dir, "scenarios/stand.yaml", "stand_ekf", {}));
  RunOutcome outcome;
  RunAndExpectPass(sc, Options(dir, "ethercat", "ethercat"), &outcome);
  ExpectCleanBus(outcome);
  // the veth pair lived in the run's own namespace: the host never had it
  EXPECT_EQ(if_nametoindex(kMasterInterface), 0u);
  EXPECT_EQ(if_nametoindex(kSlaveInterface), 0u);
}

// trot_forward_realistic.yaml (realistic sensors, the EKF) walked over both transports: the
// same criteria hold, and the robot went as far
TEST(EthercatScenario, TrotPassesOverEthercatAsOverSharedMemory) {
  SKIP_WITHOUT_PRIVATE_NETWORK();
  const std::string dir = testing::ScratchDir();
  const auto sc = scenario::LoadScenario(testing::SourcePath("scenarios/trot_forward_realistic.yaml"));
  const Metrics shm = RunAndExpectPass(sc, Options(dir, "shm", "sim"));
  RunOutcome outcome;
  const Metrics bus = RunAndExpectPass(sc, Options(dir, "ethercat", "ethercat"), &outcome);
  ExpectCleanBus(outcome);
  EXPECT_GT(bus.stance_phases, 10);
  EXPECT_NEAR(bus.final_base_xy[0], shm.final_base_xy[0], 0.5) << "7.2 m commanded over 18 s";
  EXPECT_GT(bus.final_base_xy[0], 5.0);
  const nlohmann::json c = common::ReadJsonFile(outcome.run_dir + "/controller_summary.json");
  EXPECT_TRUE(c["locomotion_started"].get<bool>());
  EXPECT_EQ(c["gait_mode_at_end"], "stand");
}

TEST(EthercatScenario, LockstepRunsOverEthercatAreBitIdentical) {
  SKIP_WITHOUT_PRIVATE_NETWORK();
  const std::string dir = testing::ScratchDir();
  const auto sc = scenario::LoadScenario(testing::WriteScenarioVariant(
      dir, "scenarios/trot_forward_realistic.yaml", "trot_ekf_short", {{"duration_s: 26.0", "duration_s: 7.0"}}));
  const RunOutcome a = RunScenario(sc, Options(dir, "a", "ethercat"));
  const RunOutcome b = RunScenario(sc, Options(dir, "b", "ethercat"));
  EXPECT_TRUE(a.problem.empty()) << a.problem;
  EXPECT_TRUE(b.problem.empty()) << b.problem;
  const std::string log_a = testing::ReadFile(a.run_dir + "/sim_log.csv");
  EXPECT_GT(log_a.size(), 100000u);
  EXPECT_EQ(log_a, testing::ReadFile(b.run_dir + "/sim_log.csv"));
  const nlohmann::json c = common::ReadJsonFile(a.run_dir + "/controller_summary.json");
  EXPECT_GT(c["planner_cycles"].get<int>(), 50) << "the planner ran during the compared runs";
}

// the depth frames cross over the side channel and are fused as over shared memory
TEST(EthercatScenario, DepthFramesReachTheMapOverTheSideChannel) {
  SKIP_WITHOUT_PRIVATE_NETWORK();
  const std::string dir = testing::ScratchDir();
  const auto sc = scenario::LoadScenario(
      testing::WriteScenarioVariant(dir, "scenarios/perception_step.yaml", "perception_step_ekf",
                                    {{"duration_s: 4.0", "duration_s: 2.0"}, {"model: stereo_noise", "model: ideal"}}));
  RunOutcome outcome;
  RunAndExpectPass(sc, Options(dir, "ethercat", "ethercat"), &outcome);
  const nlohmann::json c = common::ReadJsonFile(outcome.run_dir + "/controller_summary.json");
  EXPECT_GE(c["depth_frames_fused"].get<int>(), 2 * 15 - 2);
  EXPECT_EQ(c["depth_frames_dropped"].get<int>(), 0);
  // lock-step: a frame precedes the state of its instant; only the one taken during the
  // bus bring-up (the first 20 ms, before the controller's first tick) waits longer
  EXPECT_LE(c["depth_frames_late"].get<int>(), 1);
  EXPECT_TRUE(std::filesystem::exists(outcome.run_dir + "/map.csv"));
}

// the master killed: no frame comes any more; the world goes on, each drive's ESC trips
// its sync-manager watchdog 100 ms (bus config) of simulated time later and the drive damps
TEST(EthercatScenario, AKilledControllerLeavesTheDrivesToTheirWatchdog) {
  SKIP_WITHOUT_PRIVATE_NETWORK();
  const std::string dir = testing::ScratchDir();
  const auto sc = scenario::LoadScenario(testing::ShortStand(
      dir, "kill_controller_ekf", 6.0, "\nfaults:\n  kill_controller_at_s: 1.0\nsim:\n  controller_timeout_s: 0.5\n"));
  const RunOutcome outcome = RunScenario(sc, Options(dir, "ethercat", "ethercat"));
  EXPECT_NE(outcome.problem.find("stride-controller killed by the injected fault faults.kill_controller_at_s"),
            std::string::npos)
      << outcome.problem;
  const nlohmann::json sim = common::ReadJsonFile(outcome.run_dir + "/sim_summary.json");
  EXPECT_EQ(sim["status"], "controller_lost");
  const double lost_at = sim["controller_lost_at_s"].get<double>();
  EXPECT_GT(lost_at, 0.99);
  EXPECT_EQ(sim["watchdog_trips"].get<int>(), 12) << "every drive's ESC; the IMU has no outputs";
  EXPECT_NEAR(sim["first_watchdog_damping_s"].get<double>(), lost_at + 0.1, 0.008);  // within 3 periods
  // the log: every joint damping from then on
  const Series log = ReadCsv(outcome.run_dir + "/sim_log.csv");
  const int t = log.Column("t"), w = log.Column("watchdog_joints");
  for (const auto& row : log.rows) {
    if (row[t] > lost_at + 0.11) EXPECT_EQ(row[w], 12) << "t = " << row[t];
    if (row[t] < lost_at) EXPECT_EQ(row[w], 0) << "t = " << row[t];
  }
}

// ground truth never crosses the bus: a scenario on the ground-truth config is bad
// input, found before anything is written (no privileges needed)
TEST(EthercatScenario, AGroundTruthControllerConfigIsRefusedBeforeAnythingIsWritten) {
  const std::string dir = testing::ScratchDir();
  const std::string path = testing::WriteScenarioVariant(dir, "scenarios/stand.yaml", "stand_ground_truth", {},
                                                         "\ncontroller_config: config/controller/ground_truth.yaml\n");
  const auto sc = scenario::LoadScenario(path);
  try {
    RunScenario(sc, Options(dir, "refused", "ethercat"));
    FAIL() << "a ground-truth config ran over EtherCAT";
  } catch (const config::ConfigError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("stand_ground_truth.yaml"), std::string::npos) << m;
    EXPECT_NE(m.find("estimation.estimator: ground_truth"), std::string::npos) << m;
    EXPECT_NE(m.find("config/controller/default.yaml"), std::string::npos) << m;
  }
  EXPECT_FALSE(std::filesystem::exists(dir + "/results")) << "something was written";
  EXPECT_EQ(testing::Stride(dir, "run " + path + " --hal ethercat --results " + dir + "/results"), 2);
  EXPECT_NE(testing::ReadFile(dir + "/out.txt").find("never crosses the bus"), std::string::npos);
  EXPECT_FALSE(std::filesystem::exists(dir + "/results"));
}

}  // namespace
}  // namespace stride::runner
