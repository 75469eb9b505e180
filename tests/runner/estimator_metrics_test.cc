// The estimator's accuracy metrics (tools/runner/estimator_metrics.h) on synthetic logs
// whose errors are known in closed form: the truth walks along x at 0.4 m/s (yawing
// slowly, swaying sideways), the estimate has a velocity error, a constant roll error, a
// pitch error that oscillates, and a yaw error that grows; and the criteria's checks in
// metrics.json.
#include "tools/runner/estimator_metrics.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <fstream>

#include "common/json_file.h"
#include "test_support/test_paths.h"
#include "tools/runner/metrics.h"

namespace stride::runner {
namespace {

constexpr double kDt = 0.0025;
constexpr double kDeg = M_PI / 180.0;

struct Errors {
  Eigen::Vector3d velocity = Eigen::Vector3d(0.02, -0.01, 0.005);  // m/s, constant
  double roll = 0.5 * kDeg;                                        // constant
  double pitch = 0.8 * kDeg;                                       // amplitude of a sine
  double yaw_rate = 0.1 * kDeg;                                    // rad/s, growing yaw error
};

// sim_log.csv for 0 <= t <= 10 s and controller_ticks.csv for 2 <= t <= 10 s (walking ticks)
void WriteLogs(const std::string& dir, const Errors& e) {
  std::ofstream truth(dir + "/sim_log.csv"), ticks(dir + "/controller_ticks.csv");
  truth << "t,px,py,pz,qw,qx,qy,qz,vx,vy,vz,wz,body_contact\n";
  ticks << "t,yaw,pitch,roll,est_px,est_py,est_pz,est_vx,est_vy,est_vz\n";
  truth.precision(12);
  ticks.precision(12);
  for (int k = 0; k * kDt <= 10.0 + 1e-9; ++k) {
    const double t = k * kDt;
    const double yaw = 0.02 * t, pitch = 0.01, roll = -0.02;
    // swaying 5 cm sideways at 1 Hz: not distance walked
    const Eigen::Vector3d p(0.4 * t, 0.05 * std::sin(2 * M_PI * t), 0.5),
        v(0.4, 0.1 * M_PI * std::cos(2 * M_PI * t), 0.0);
    const Eigen::Quaterniond q = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) *
                                 Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()) *
                                 Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX());
    truth << t << "," << p.x() << "," << p.y() << "," << p.z() << "," << q.w() << "," << q.x() << "," << q.y() << ","
          << q.z() << "," << v.x() << "," << v.y() << "," << v.z() << ",0.02,0\n";
    if (t < 2.0 - 1e-9) continue;
    // the estimate: its own frame (offset at the start), a velocity error that integrates
    const Eigen::Vector3d p_est = p + Eigen::Vector3d(0.3, -0.2, 0.1) + (t - 2.0) * e.velocity;
    const Eigen::Vector3d v_est = v + e.velocity;
    ticks << t << "," << yaw + 0.05 + e.yaw_rate * (t - 2.0) << "," << pitch + e.pitch * std::sin(2 * M_PI * t) << ","
          << roll + e.roll << "," << p_est.x() << "," << p_est.y() << "," << p_est.z() << "," << v_est.x() << ","
          << v_est.y() << "," << v_est.z() << "\n";
  }
}

TEST(EstimatorAccuracy, ErrorsAndDriftsAreTheKnownOnes) {
  const std::string dir = testing::ScratchDir();
  const Errors e;
  WriteLogs(dir, e);
  const EstimatorAccuracy a =
      ComputeEstimatorAccuracy(ReadCsv(dir + "/sim_log.csv"), ReadCsv(dir + "/controller_ticks.csv"), 3.0);
  EXPECT_EQ(a.samples, 2801);  // 3 .. 10 s
  EXPECT_NEAR(a.from_s, 3.0, 1e-9);
  EXPECT_NEAR(a.to_s, 10.0, 1e-9);
  EXPECT_NEAR(a.distance_m, 0.4 * 7.0, 0.03);  // the sway adds no distance walked
  EXPECT_NEAR(a.velocity_rms_mps, e.velocity.norm(), 1e-9);
  EXPECT_NEAR(a.horizontal_velocity_rms_mps, e.velocity.head<2>().norm(), 1e-9);
  // roll constant, pitch a sine over whole periods: mean square (r^2 + p^2 / 2) / 2
  EXPECT_NEAR(a.roll_pitch_rms_deg, std::sqrt((0.25 + 0.64 / 2) / 2), 5e-4);
  EXPECT_NEAR(a.roll_pitch_max_deg, 0.8, 1e-4);
  EXPECT_NEAR(a.horizontal_drift_m, 7.0 * e.velocity.head<2>().norm(), 1e-9);
  EXPECT_NEAR(a.vertical_drift_m, 7.0 * 0.005, 1e-9);
  EXPECT_NEAR(a.yaw_drift_deg, 0.7, 1e-6);
  EXPECT_NEAR(a.horizontal_drift_fraction, 7.0 * e.velocity.head<2>().norm() / a.distance_m, 1e-9);
  EXPECT_NEAR(a.vertical_drift_fraction, 0.035 / a.distance_m, 1e-9);
  EXPECT_NEAR(a.yaw_drift_deg_per_m, 0.7 / a.distance_m, 1e-6);
}

TEST(EstimatorAccuracy, NothingToScore) {
  const std::string dir = testing::ScratchDir();
  WriteLogs(dir, Errors{});
  const Series truth = ReadCsv(dir + "/sim_log.csv");
  EXPECT_EQ(ComputeEstimatorAccuracy(truth, Series{}, 3.0).samples, 0);
  EXPECT_FALSE(ComputeEstimatorAccuracy(truth, Series{}, 3.0).not_scored.empty());
  EXPECT_EQ(ComputeEstimatorAccuracy(truth, ReadCsv(dir + "/controller_ticks.csv"), 11.0).samples, 0);
  // a short walk: errors scored, drift per metre not
  const EstimatorAccuracy a = ComputeEstimatorAccuracy(truth, ReadCsv(dir + "/controller_ticks.csv"), 9.0);
  EXPECT_GT(a.samples, 0);
  EXPECT_LT(a.distance_m, kMinDriftDistanceM);
  EXPECT_TRUE(std::isnan(a.horizontal_drift_fraction));
  EXPECT_NEAR(a.velocity_rms_mps, Errors{}.velocity.norm(), 1e-9);
}

// with realistic sensors a tick's stamp lies between two log rows (the joints' sampling
// time): an exact estimate of a surging, pitching base at those stamps scores as exact
// (the truth interpolated), not as the 3 mm/s a nearest-row match would give
TEST(EstimatorAccuracy, TheTruthIsTakenAtTheTicksStamp) {
  const std::string dir = testing::ScratchDir();
  std::ofstream truth(dir + "/sim_log.csv"), ticks(dir + "/controller_ticks.csv");
  truth << "t,px,py,pz,qw,qx,qy,qz,vx,vy,vz,wz,body_contact\n";
  ticks << "t,yaw,pitch,roll,est_px,est_py,est_pz,est_vx,est_vy,est_vz\n";
  truth.precision(12);
  ticks.precision(12);
  const double w = 2 * M_PI * 2.0;
  const auto row = [&](std::ofstream& out, double t, bool tick) {
    const double x = 0.4 * t - 0.2 / w * std::cos(w * t), vx = 0.4 + 0.2 * std::sin(w * t);
    const double pitch = 0.05 * std::sin(w * t);
    if (tick) {
      out << t << ",0," << pitch << ",0," << x << ",0,0.5," << vx << ",0,0\n";
      return;
    }
    const Eigen::Quaterniond q(Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()));
    out << t << "," << x << ",0,0.5," << q.w() << "," << q.x() << "," << q.y() << "," << q.z() << "," << vx
        << ",0,0,0,0\n";
  };
  for (int k = 0; k <= 4000; ++k) row(truth, k * kDt, false);
  for (int k = 0; k < 4000; ++k) row(ticks, k * kDt + 0.5 * kDt, true);
  truth.close();
  ticks.close();
  const EstimatorAccuracy a =
      ComputeEstimatorAccuracy(ReadCsv(dir + "/sim_log.csv"), ReadCsv(dir + "/controller_ticks.csv"), 1.0);
  EXPECT_EQ(a.samples, 3600);
  EXPECT_LT(a.velocity_rms_mps, 1e-4);
  EXPECT_LT(a.roll_pitch_rms_deg, 1e-3);
  EXPECT_LT(a.horizontal_drift_m, 1e-6);
}

const Check* Find(const Metrics& m, const std::string& name) {
  for (const auto& c : m.checks) {
    if (c.name == name) return &c;
  }
  return nullptr;
}

TEST(EstimatorAccuracy, CriteriaAreChecksInMetricsJson) {
  RunOutcome outcome;
  outcome.run_dir = testing::ScratchDir();
  WriteLogs(outcome.run_dir, Errors{});
  scenario::Scenario sc;
  sc.name = "estimate";
  sc.duration_s = 10.0;
  sc.criteria.no_safety_trips = false;  // no controller summary here
  scenario::Criteria::Estimator bounds;
  bounds.velocity_rms_max = 0.05;       // 0.0229: passes
  bounds.roll_pitch_rms_max_deg = 0.5;  // 0.54: fails
  bounds.drift_max_fraction = 0.1;      // 0.056: passes
  sc.criteria.estimator = bounds;
  const Metrics m = ComputeMetrics(sc, outcome);
  ASSERT_NE(Find(m, "estimator_velocity_rms_mps"), nullptr);
  EXPECT_TRUE(Find(m, "estimator_velocity_rms_mps")->passed);
  EXPECT_FALSE(Find(m, "estimator_roll_pitch_rms_deg")->passed);
  EXPECT_TRUE(Find(m, "estimator_horizontal_drift_fraction")->passed);
  EXPECT_EQ(Find(m, "estimator_vertical_drift_fraction"), nullptr) << "no bound, no check";
  EXPECT_FALSE(m.passed);
  const nlohmann::ordered_json j = MetricsToJson(sc, outcome, m);
  EXPECT_NEAR(j["estimator"]["velocity_rms_mps"].get<double>(), Errors{}.velocity.norm(), 1e-9);
  EXPECT_EQ(j["checks"]["estimator_horizontal_drift_fraction"]["limit"].get<double>(), 0.1);

  // without the controller's ticks the checks fail and say why
  std::filesystem::remove(outcome.run_dir + "/controller_ticks.csv");
  const Metrics none = ComputeMetrics(sc, outcome);
  ASSERT_NE(Find(none, "estimator_velocity_rms_mps"), nullptr);
  EXPECT_FALSE(Find(none, "estimator_velocity_rms_mps")->passed);
  EXPECT_NE(Find(none, "estimator_velocity_rms_mps")->text.find("not scored"), std::string::npos);
  EXPECT_EQ(MetricsToJson(sc, outcome, none)["estimator"]["not_scored"].get<std::string>(), none.estimator.not_scored);
}

}  // namespace
}  // namespace stride::runner
