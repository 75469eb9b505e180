// Scenario metrics and pass criteria, computed from the run's files:
// sim_log.csv (ground truth), sim_summary.json and controller_summary.json.
//   base height  : |z - target| <= tolerance for t >= settle_time_s
//   tilt         : |roll|, |pitch| <= max_tilt_deg for t >= settle_time_s
//   no fall      : z >= min_base_height throughout
//   body contact : no non-foot robot geom touched the terrain
//   safety       : the controller's safety layer never latched
//   processes    : both exited with code 0 and the run covered the whole duration
//   interrupted  : a run stopped by SIGINT / SIGTERM fails (check not_interrupted)
//   stance slip  : sliding of each stance foot's contact point (StanceSlipTracker below),
//                  per contact phase of the simulator's foot contact flag
//   reach        : the first log time t at which the base position (px, py) lies in the
//                  goal region; passes when t <= by_s (value: t, or "not reached")
//   estimator    : the state estimate (controller_ticks.csv) against the truth, from
//                  settle_time_s on (tools/runner/estimator_metrics.h): velocity and
//                  roll/pitch RMS error, position and yaw drift per metre walked; reported
//                  for every walking run, checked against criteria.estimator's bounds
//   map drift    : the map's heights against the feet and the footholds against the
//                  scene (tools/runner/map_drift_metrics.h); reported, not checked
#pragma once

#include <Eigen/Core>
#include <array>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "scenarios/parser/scenario.h"
#include "tools/runner/estimator_metrics.h"
#include "tools/runner/map_drift_metrics.h"
#include "tools/runner/scenario_runner.h"

namespace stride::runner {

struct Check {
  std::string name;
  double value = 0.0;
  double limit = 0.0;
  bool passed = false;
  std::string text;  // non-empty: the value in words, shown instead of `value` (e.g. "not reached")
};

// "2.35" or the check's text: how a check's value is printed in tables and messages.
std::string FormatCheckValue(const Check& check, const char* format = "%.6g");

struct Metrics {
  double simulated_s = 0.0;
  double min_base_height = 0.0;
  double mean_base_height_settled = 0.0;
  double max_height_error_settled = 0.0;
  double max_tilt_deg_settled = 0.0;
  int body_contact_samples = 0;
  bool safety_latched = false;
  std::string safety_reason;
  double controller_tick_median_us = 0.0;
  double controller_tick_max_us = 0.0;
  double real_time_factor = 0.0;  // simulated seconds per wall second
  // locomotion
  double velocity_rms = 0.0;                          // m/s, windowed base velocity vs command
  double yaw_rate_rms = 0.0;                          // rad/s
  int velocity_samples = 0;                           // scored samples
  double max_stance_slip = 0.0;                       // m, contact-point sliding (StanceSlipTracker::slip)
  double max_stance_slip_t = 0.0;                     // s, when it was reached
  int max_stance_slip_leg = -1;                       // which leg (LF RF LH RH)
  double min_hip_foot_t = 0.0, max_hip_foot_t = 0.0;  // s, when the extremes were reached
  int min_hip_foot_leg = -1, max_hip_foot_leg = -1;   // which leg (LF RF LH RH)
  int stance_phases = 0;
  double max_stance_foot_travel = 0.0;  // m, foot-centre displacement (includes rolling)
  // m: the minimum over feet in contact (the plan's limit is for stance legs), the maximum
  // over all feet
  double min_hip_foot_distance = 0.0, max_hip_foot_distance = 0.0;
  double min_hip_foot_distance_swing = 1e9;   // m, feet in the air only (a swing folds the leg)
  double max_hip_foot_distance_stance = 0.0;  // m, feet in contact only
  // traversal
  std::optional<double> reach_time_s;     // s, first time in the goal region (none: never)
  std::array<double, 2> final_base_xy{};  // m, world, the last log sample
  double max_base_x = 0.0;                // m, world, the furthest the base got along x
  // the estimator's accuracy (walking runs; samples 0: not scored)
  EstimatorAccuracy estimator;
  // the map's heights relative to the feet (runs with a depth camera)
  MapDriftAccuracy map_drift;
  std::vector<Check> checks;
  bool passed = false;
};

// Slip of one stance foot, a sphere of radius r, over one contact phase: the horizontal
// (world xy) displacement of the sphere's material point at the contact p = c - r z
// (flat ground: the log has no contact normal). With c the sphere centre and dtheta_k
// the world rotation vector of the foot body from sample k-1 to k,
//   slip   = | (c - c_ref)_xy - r sum_k (dtheta_k x z)_xy |     [m]
//   travel = | (c - c_ref)_xy |                                  [m]
// (sums from the reference sample on). A sphere rolling without sliding moves its centre by
// r dtheta x z, so it has travel but zero slip; a foot sliding without turning has
// slip = travel. The reference is the `reference_sample`-th sample of the phase (the
// 4th: 10 ms after touch-down at 400 Hz), so the touch-down impact is not scored.
class StanceSlipTracker {
 public:
  explicit StanceSlipTracker(double foot_radius_m, int reference_sample = 4)
      : radius_(foot_radius_m), reference_sample_(reference_sample) {}

  struct Sample {
    bool phase_started = false;  // this sample is the reference of a new phase
    bool scored = false;         // past the reference: slip and travel are valid
    double slip = 0.0;           // [m]
    double travel = 0.0;         // [m]
  };
  // One log sample: the contact flag, foot centre [m, world] and foot-body orientation.
  // A sample without contact ends the phase.
  Sample Add(bool contact, const Eigen::Vector3d& p_world_foot, const Eigen::Matrix3d& R_world_foot);

 private:
  double radius_;
  int reference_sample_;
  int run_ = 0;  // samples into the current contact phase
  Eigen::Matrix3d R_previous_ = Eigen::Matrix3d::Identity();
  Eigen::Vector2d p_reference_ = Eigen::Vector2d::Zero();
  Eigen::Vector2d rolling_ = Eigen::Vector2d::Zero();  // r sum (dtheta x z)_xy since the reference
};

// A time series read from a CSV file with a header row.
struct Series {
  std::vector<std::string> columns;
  std::vector<std::vector<double>> rows;
  int Column(const std::string& name) const;  // throws if absent
};
// Throws std::runtime_error naming the file if it cannot be opened; an empty file
// gives an empty series.
Series ReadCsv(const std::string& path);

// The first log time at which the base is in `goal` (none: never); columns t, px, py.
std::optional<double> FirstTimeInRegion(const Series& log, const scenario::Criteria::Reach& goal);

Metrics ComputeMetrics(const scenario::Scenario& scenario, const RunOutcome& outcome);
nlohmann::ordered_json MetricsToJson(const scenario::Scenario& scenario, const RunOutcome& outcome,
                                     const Metrics& metrics);

}  // namespace stride::runner
