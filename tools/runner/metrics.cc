#include "tools/runner/metrics.h"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace stride::runner {
namespace {

constexpr double kRadToDeg = 180.0 / M_PI;

void AddCheck(Metrics& m, const std::string& name, double value, double limit, bool passed) {
  m.checks.push_back({name, value, limit, passed});
}

}  // namespace

int Series::Column(const std::string& name) const {
  const auto it = std::find(columns.begin(), columns.end(), name);
  if (it == columns.end()) throw std::runtime_error("log has no column '" + name + "'");
  return static_cast<int>(it - columns.begin());
}

Series ReadCsv(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error(path + ": cannot open");
  Series s;
  std::string line;
  if (!std::getline(in, line)) return s;  // a process killed before its first flush
  std::stringstream header(line);
  for (std::string c; std::getline(header, c, ',');) s.columns.push_back(c);
  while (std::getline(in, line)) {
    std::vector<double> row;
    row.reserve(s.columns.size());
    const char* p = line.c_str();
    char* end = nullptr;
    while (*p) {
      row.push_back(std::strtod(p, &end));
      p = (*end == ',') ? end + 1 : end;
      if (end == p && *p) break;
    }
    if (row.size() == s.columns.size()) s.rows.push_back(std::move(row));
  }
  return s;
}

Metrics ComputeMetrics(const scenario::Scenario& sc, const RunOutcome& outcome) {
  Metrics m;
  const auto& cr = sc.criteria;
  const std::string log_path = outcome.run_dir + "/sim_log.csv";
  Series log;
  if (std::filesystem::exists(log_path)) log = ReadCsv(log_path);
  double sum_height = 0.0;
  int settled = 0;
  m.min_base_height = log.rows.empty() ? 0.0 : 1e9;
  if (!log.rows.empty()) {
    const int t = log.Column("t"), z = log.Column("pz"), qw = log.Column("qw"),
              qx = log.Column("qx"), qy = log.Column("qy"), qz = log.Column("qz"),
              body = log.Column("body_contact");
    for (const auto& r : log.rows) {
      m.simulated_s = r[t];
      m.min_base_height = std::min(m.min_base_height, r[z]);
      m.body_contact_samples += r[body] > 0.5;
      if (r[t] < cr.settle_time_s) continue;
      const double w = r[qw], x = r[qx], y = r[qy], k = r[qz];
      const double roll = std::atan2(2 * (w * x + y * k), 1 - 2 * (x * x + y * y));
      const double pitch = std::asin(std::clamp(2 * (w * y - k * x), -1.0, 1.0));
      m.max_tilt_deg_settled =
          std::max({m.max_tilt_deg_settled, std::abs(roll) * kRadToDeg, std::abs(pitch) * kRadToDeg});
      if (cr.base_height_target) {
        m.max_height_error_settled =
            std::max(m.max_height_error_settled, std::abs(r[z] - *cr.base_height_target));
      }
      sum_height += r[z];
      ++settled;
    }
  }
  m.mean_base_height_settled = settled ? sum_height / settled : 0.0;
  const std::string controller_summary = outcome.run_dir + "/controller_summary.json";
  if (std::filesystem::exists(controller_summary)) {
    const YAML::Node c = YAML::LoadFile(controller_summary);
    m.safety_latched = c["safety_latched"].as<bool>();
    m.safety_reason = c["safety_reason"].as<std::string>();
    m.controller_tick_median_us = c["tick_median_us"].as<double>();
    m.controller_tick_max_us = c["tick_max_us"].as<double>();
  } else {
    m.safety_reason = "controller summary missing";
  }
  m.real_time_factor = outcome.wall_time_s > 0 ? m.simulated_s / outcome.wall_time_s : 0.0;

  const bool processes_ok = outcome.problem.empty();
  AddCheck(m, "processes_exited_cleanly", processes_ok ? 1 : 0, 1, processes_ok);
  const double period = sc.sim.control_period_s;
  AddCheck(m, "simulated_full_duration", m.simulated_s, sc.duration_s,
           m.simulated_s >= sc.duration_s - period);
  AddCheck(m, "min_base_height", m.min_base_height, cr.min_base_height,
           m.min_base_height >= cr.min_base_height);
  if (cr.base_height_target) {
    AddCheck(m, "base_height_error_after_settle", m.max_height_error_settled,
             cr.base_height_tolerance, settled > 0 && m.max_height_error_settled <= cr.base_height_tolerance);
  }
  if (cr.max_tilt_deg) {
    AddCheck(m, "max_tilt_deg_after_settle", m.max_tilt_deg_settled, *cr.max_tilt_deg,
             settled > 0 && m.max_tilt_deg_settled <= *cr.max_tilt_deg);
  }
  if (cr.no_body_contact) {
    AddCheck(m, "body_contact_samples", m.body_contact_samples, 0, m.body_contact_samples == 0);
  }
  if (cr.no_safety_trips) {
    AddCheck(m, "safety_latched", m.safety_latched ? 1 : 0, 0,
             !m.safety_latched && std::filesystem::exists(controller_summary));
  }
  m.passed = std::all_of(m.checks.begin(), m.checks.end(), [](const Check& c) { return c.passed; });
  return m;
}

common::JsonObject MetricsToJson(const scenario::Scenario& sc, const RunOutcome& o,
                                 const Metrics& m) {
  common::JsonObject checks;
  for (const auto& c : m.checks) {
    checks.Add(c.name, common::JsonObject().Add("value", c.value).Add("limit", c.limit).Add("passed", c.passed));
  }
  common::JsonObject j;
  j.Add("scenario", sc.name)
      .Add("passed", m.passed)
      .Add("problem", o.problem)
      .Add("simulated_s", m.simulated_s)
      .Add("wall_time_s", o.wall_time_s)
      .Add("real_time_factor", m.real_time_factor)
      .Add("min_base_height_m", m.min_base_height)
      .Add("mean_base_height_settled_m", m.mean_base_height_settled)
      .Add("max_height_error_settled_m", m.max_height_error_settled)
      .Add("max_tilt_deg_settled", m.max_tilt_deg_settled)
      .Add("body_contact_samples", m.body_contact_samples)
      .Add("safety_latched", m.safety_latched)
      .Add("safety_reason", m.safety_reason)
      .Add("controller_tick_median_us", m.controller_tick_median_us)
      .Add("controller_tick_max_us", m.controller_tick_max_us)
      .Add("sim_exit_code", o.sim.exit_code)
      .Add("controller_exit_code", o.controller.exit_code)
      .Add("checks", checks);
  return j;
}

}  // namespace stride::runner
