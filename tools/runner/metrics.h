// Scenario metrics and pass criteria, computed from the run's files:
// sim_log.csv (ground truth), sim_summary.json and controller_summary.json.
//   base height  : |z - target| <= tolerance for t >= settle_time_s
//   tilt         : |roll|, |pitch| <= max_tilt_deg for t >= settle_time_s
//   no fall      : z >= min_base_height throughout
//   body contact : no non-foot robot geom touched the terrain
//   safety       : the controller's safety layer never latched
//   processes    : both exited with code 0 and the run covered the whole duration
#pragma once

#include <string>
#include <vector>

#include "common/json_writer.h"
#include "tools/runner/scenario_runner.h"
#include "tools/scenario/scenario.h"

namespace stride::runner {

struct Check {
  std::string name;
  double value = 0.0;
  double limit = 0.0;
  bool passed = false;
};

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
  double velocity_rms = 0.0;      // m/s, windowed base velocity vs command
  double yaw_rate_rms = 0.0;      // rad/s
  int velocity_samples = 0;       // scored samples
  double max_stance_slip = 0.0;   // m
  double max_stance_slip_t = 0.0;  // s, when it was reached
  int max_stance_slip_leg = -1;    // which leg (LF RF LH RH)
  int stance_phases = 0;
  double min_hip_foot_distance = 0.0, max_hip_foot_distance = 0.0;  // m
  double max_hip_foot_distance_stance = 0.0;  // m, feet in contact only
  std::vector<Check> checks;
  bool passed = false;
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

Metrics ComputeMetrics(const scenario::Scenario& scenario, const RunOutcome& outcome);
common::JsonObject MetricsToJson(const scenario::Scenario& scenario, const RunOutcome& outcome,
                                 const Metrics& metrics);

}  // namespace stride::runner
