// Metrics (tools/runner/metrics.h): the stance-slip metric (sliding of the contact point,
// not the rolling of the foot sphere) and the reach-goal criterion on synthetic logs.
#include "tools/runner/metrics.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <array>
#include <cmath>
#include <fstream>

#include "common/json_file.h"
#include "test_support/test_paths.h"

namespace stride::runner {
namespace {

constexpr double kRadius = 0.03;

Eigen::Matrix3d Rotation(const Eigen::Vector3d& axis, double angle) {
  return Eigen::AngleAxisd(angle, axis.normalized()).toRotationMatrix();
}

// A phase of n samples: the foot turns about `axis` by `angle` in total and its centre
// moves by rolling (r theta x z) plus `sliding`, both linearly in time.
StanceSlipTracker::Sample RunPhase(StanceSlipTracker& tracker, int n, const Eigen::Vector3d& axis, double angle,
                                   const Eigen::Vector2d& sliding, double* max_slip, double* max_travel, int* phases) {
  const Eigen::Vector3d start(0.4, 0.3, 0.03);
  const Eigen::Matrix3d R0 = Rotation(Eigen::Vector3d(0.2, 1.0, 0.1), 0.3);
  StanceSlipTracker::Sample s;
  for (int k = 0; k < n; ++k) {
    const double a = angle * k / (n - 1);
    const Eigen::Vector3d theta = a * axis.normalized();
    const Eigen::Vector3d rolling = kRadius * theta.cross(Eigen::Vector3d::UnitZ());
    const Eigen::Vector3d slide(sliding.x() * k / (n - 1), sliding.y() * k / (n - 1), 0.0);
    s = tracker.Add(true, start + rolling + slide, Rotation(axis, a) * R0);
    *phases += s.phase_started;
    if (s.scored) {
      *max_slip = std::max(*max_slip, s.slip);
      *max_travel = std::max(*max_travel, s.travel);
    }
  }
  return s;
}

TEST(StanceSlipTracker, PureRollingIsNotSlip) {
  // 0.7 rad of shank pitch and roll in one stance phase: the centre travels ~2 cm
  const std::array<Eigen::Vector3d, 3> axes = {Eigen::Vector3d::UnitY(), Eigen::Vector3d::UnitX(),
                                               Eigen::Vector3d(1.0, -1.0, 0.3)};
  for (const Eigen::Vector3d& axis : axes) {
    StanceSlipTracker tracker(kRadius);
    double slip = 0.0, travel = 0.0;
    int phases = 0;
    RunPhase(tracker, 220, axis, 0.7, Eigen::Vector2d::Zero(), &slip, &travel, &phases);
    EXPECT_EQ(phases, 1);
    EXPECT_LT(slip, 1e-4) << axis.transpose();
    // travel from the 4th sample on: 216/219 of the rolling in the horizontal plane
    const Eigen::Vector3d a = axis.normalized();
    const double horizontal = std::hypot(a.x(), a.y());
    EXPECT_NEAR(travel, kRadius * 0.7 * horizontal * 216.0 / 219.0, 1e-4) << axis.transpose();
  }
}

TEST(StanceSlipTracker, SlidingWithoutTurningIsSlip) {
  StanceSlipTracker tracker(kRadius);
  double slip = 0.0, travel = 0.0;
  int phases = 0;
  RunPhase(tracker, 220, Eigen::Vector3d::UnitY(), 0.0, Eigen::Vector2d(0.03, -0.04), &slip, &travel, &phases);
  EXPECT_NEAR(slip, 0.05 * 216.0 / 219.0, 1e-9);
  EXPECT_NEAR(travel, slip, 1e-12);
}

TEST(StanceSlipTracker, SlidingWhileRollingCountsOnlyTheSliding) {
  StanceSlipTracker tracker(kRadius);
  double slip = 0.0, travel = 0.0;
  int phases = 0;
  RunPhase(tracker, 220, Eigen::Vector3d::UnitY(), 0.7, Eigen::Vector2d(0.0, 0.01), &slip, &travel, &phases);
  EXPECT_NEAR(slip, 0.01 * 216.0 / 219.0, 1e-4);
  EXPECT_GT(travel, 0.02);
}

TEST(StanceSlipTracker, ReferenceAfterTouchDownAndResetOnLiftOff) {
  StanceSlipTracker tracker(kRadius);
  const Eigen::Matrix3d I = Eigen::Matrix3d::Identity();
  // touch-down impact in the first three samples is not scored
  EXPECT_FALSE(tracker.Add(true, {0.0, 0.0, 0.03}, I).scored);
  EXPECT_FALSE(tracker.Add(true, {0.005, 0.0, 0.03}, I).scored);
  EXPECT_FALSE(tracker.Add(true, {0.010, 0.0, 0.03}, I).scored);
  const auto reference = tracker.Add(true, {0.010, 0.0, 0.03}, I);
  EXPECT_TRUE(reference.phase_started);
  EXPECT_FALSE(reference.scored);
  const auto after = tracker.Add(true, {0.013, 0.0, 0.03}, I);
  EXPECT_TRUE(after.scored);
  EXPECT_FALSE(after.phase_started);
  EXPECT_NEAR(after.slip, 0.003, 1e-12);
  // lift-off ends the phase; the next one has its own reference
  EXPECT_FALSE(tracker.Add(false, {0.2, 0.0, 0.1}, I).scored);
  for (int k = 0; k < 3; ++k) EXPECT_FALSE(tracker.Add(true, {0.3, 0.0, 0.03}, I).scored);
  EXPECT_TRUE(tracker.Add(true, {0.3, 0.0, 0.03}, I).phase_started);
  EXPECT_NEAR(tracker.Add(true, {0.3, 0.001, 0.03}, I).slip, 0.001, 1e-12);
}

// A sim_log.csv with the columns the base metrics read: the base moves along x at
// `speed` from t = 0, 400 Hz, for `duration_s`.
std::string WriteBaseLog(const std::string& dir, double speed, double duration_s) {
  std::ofstream out(dir + "/sim_log.csv");
  out << "t,px,py,pz,qw,qx,qy,qz,vx,vy,wz,body_contact\n";
  for (int k = 0; k * 0.0025 <= duration_s + 1e-9; ++k) {
    const double t = k * 0.0025;
    out << t << "," << speed * t << ",0.1,0.55,1,0,0,0," << speed << ",0,0,0\n";
  }
  return dir;
}

scenario::Scenario ReachScenario(double x_min, double by_s) {
  scenario::Scenario sc;
  sc.name = "reach";
  sc.duration_s = 10.0;
  sc.criteria.no_safety_trips = false;  // no controller summary in these tests
  scenario::Criteria::Reach goal;
  goal.x_min = x_min;
  goal.by_s = by_s;
  sc.criteria.reach = goal;
  return sc;
}

const Check& Find(const Metrics& m, const std::string& name) {
  for (const auto& c : m.checks) {
    if (c.name == name) return c;
  }
  ADD_FAILURE() << "no check " << name;
  static const Check none;
  return none;
}

TEST(ReachGoal, FirstTimeInRegionIsTheFirstSampleInside) {
  Series log;
  log.columns = {"t", "px", "py"};
  log.rows = {{0.0, 0.0, 0.0}, {1.0, 1.0, 0.6}, {2.0, 2.0, 0.2}, {3.0, 3.0, 0.0}, {4.0, 1.0, 0.0}};
  scenario::Criteria::Reach goal;
  goal.x_min = 1.0;
  goal.y_max = 0.5;
  goal.by_s = 10.0;
  EXPECT_EQ(FirstTimeInRegion(log, goal), 2.0);  // at t = 1 it is beside the region
  goal.x_max = 1.5;
  EXPECT_EQ(FirstTimeInRegion(log, goal), 4.0);  // passed through above it, came back
  goal.x_min = 5.0;
  goal.x_max.reset();
  EXPECT_FALSE(FirstTimeInRegion(log, goal).has_value());
  EXPECT_FALSE(FirstTimeInRegion(Series{}, goal).has_value());
}

TEST(ReachGoal, ReachedInTimePassesAndIsReportedWithItsTime) {
  RunOutcome outcome;
  outcome.run_dir = WriteBaseLog(testing::ScratchDir(), 0.3, 10.0);
  const scenario::Scenario sc = ReachScenario(2.4, 9.0);
  const Metrics m = ComputeMetrics(sc, outcome);
  const Check& reach = Find(m, "reach_goal_s");
  EXPECT_TRUE(reach.passed);
  EXPECT_NEAR(reach.value, 8.0, 0.003);  // 2.4 m at 0.3 m/s
  EXPECT_EQ(reach.limit, 9.0);
  EXPECT_NEAR(m.max_base_x, 3.0, 1e-9);
  EXPECT_NEAR(m.final_base_xy[1], 0.1, 1e-12);
  const auto j = MetricsToJson(sc, outcome, m);
  EXPECT_NEAR(j["checks"]["reach_goal_s"]["value"].get<double>(), 8.0, 0.003);
  EXPECT_EQ(j["checks"]["reach_goal_s"]["limit"].get<double>(), 9.0);
  EXPECT_NEAR(j["reach_time_s"].get<double>(), 8.0, 0.003);
  EXPECT_FALSE(j["blind"].get<bool>());
}

TEST(ReachGoal, ReachedLateFails) {
  RunOutcome outcome;
  outcome.run_dir = WriteBaseLog(testing::ScratchDir(), 0.3, 10.0);
  const Metrics m = ComputeMetrics(ReachScenario(2.4, 7.5), outcome);
  EXPECT_FALSE(Find(m, "reach_goal_s").passed);
  EXPECT_NEAR(Find(m, "reach_goal_s").value, 8.0, 0.003);
  EXPECT_FALSE(m.passed);
}

TEST(ReachGoal, NotReachedFailsAndSaysSoInMetricsJson) {
  RunOutcome outcome;
  outcome.run_dir = WriteBaseLog(testing::ScratchDir(), 0.1, 10.0);
  outcome.blind = true;
  const scenario::Scenario sc = ReachScenario(2.6, 10.0);
  const Metrics m = ComputeMetrics(sc, outcome);
  const Check& reach = Find(m, "reach_goal_s");
  EXPECT_FALSE(reach.passed);
  EXPECT_EQ(reach.text, "not reached");
  EXPECT_EQ(FormatCheckValue(reach), "not reached");
  EXPECT_FALSE(m.reach_time_s.has_value());
  // the round trip through the file, as a reader of metrics.json sees it
  const std::string path = outcome.run_dir + "/metrics.json";
  common::WriteFileAtomically(path, common::DumpJson(MetricsToJson(sc, outcome, m)));
  const nlohmann::json j = common::ReadJsonFile(path);
  EXPECT_EQ(j["checks"]["reach_goal_s"]["value"].get<std::string>(), "not reached");
  EXPECT_EQ(j["checks"]["reach_goal_s"]["limit"].get<double>(), 10.0);
  EXPECT_FALSE(j["checks"]["reach_goal_s"]["passed"].get<bool>());
  EXPECT_TRUE(j["reach_time_s"].is_null());
  EXPECT_NEAR(j["max_base_x_m"].get<double>(), 1.0, 1e-9);
  EXPECT_TRUE(j["blind"].get<bool>());
}

TEST(ReachGoal, NoLogIsNotReached) {
  RunOutcome outcome;
  outcome.run_dir = testing::ScratchDir();
  const Metrics m = ComputeMetrics(ReachScenario(1.0, 5.0), outcome);
  EXPECT_FALSE(Find(m, "reach_goal_s").passed);
  EXPECT_EQ(Find(m, "reach_goal_s").text, "not reached");
}

}  // namespace
}  // namespace stride::runner
