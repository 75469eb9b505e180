#include "tools/runner/metrics.h"

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <memory>

#include "common/json_file.h"
#include "common/rotations.h"
#include "model/robot_model.h"
#include "tools/runner/interrupt.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace stride::runner {
namespace {

constexpr double kRadToDeg = 180.0 / M_PI;

void AddCheck(Metrics& m, const std::string& name, double value, double limit, bool passed,
              const std::string& text = "") {
  m.checks.push_back({name, value, limit, passed, text});
}

// Commanded (vx, vy, yaw rate) at time t from the scenario timeline (stand: zero).
std::array<double, 3> CommandAt(const scenario::Scenario& sc, double t) {
  std::array<double, 3> v{};
  for (const auto& c : sc.commands) {
    if (c.t > t) break;
    v = c.behavior == command::Behavior::kWalk ? c.velocity : std::array<double, 3>{};
  }
  return v;
}

bool InTransient(const scenario::Scenario& sc, double t, double transient_s) {
  for (const auto& c : sc.commands) {
    if (t >= c.t && t < c.t + transient_s) return true;
  }
  return false;
}

void LocomotionMetrics(const scenario::Scenario& sc, const RunOutcome& outcome, const Series& log, Metrics& m) {
  const auto& cr = sc.criteria;
  if (log.rows.empty()) return;
  const int t = log.Column("t"), vx = log.Column("vx"), vy = log.Column("vy"), wz = log.Column("wz"),
            qw = log.Column("qw"), qx = log.Column("qx"), qy = log.Column("qy"), qz = log.Column("qz");
  if (cr.velocity_tracking) {
    const auto& vt = *cr.velocity_tracking;
    const double dt = log.rows.size() > 1 ? log.rows[1][t] - log.rows[0][t] : sc.sim.control_period_s;
    const size_t window = std::max<size_t>(1, static_cast<size_t>(std::lround(vt.window_s / dt)));
    double sum[3] = {0, 0, 0}, sq_lin = 0.0, sq_yaw = 0.0;
    std::vector<std::array<double, 3>> hv(log.rows.size());
    for (size_t i = 0; i < log.rows.size(); ++i) {
      const auto& r = log.rows[i];
      const double yaw = common::ZyxFromQuat(r[qw], r[qx], r[qy], r[qz]).yaw;
      const double c = std::cos(yaw), s = std::sin(yaw);
      hv[i] = {c * r[vx] + s * r[vy], -s * r[vx] + c * r[vy], r[wz]};
      for (int k = 0; k < 3; ++k) sum[k] += hv[i][k];
      if (i >= window) {
        for (int k = 0; k < 3; ++k) sum[k] -= hv[i - window][k];
      }
      const double time = r[t];
      if (i + 1 < window || time < cr.settle_time_s || InTransient(sc, time, vt.transient_s)) continue;
      const auto cmd = CommandAt(sc, time);
      const double ex = sum[0] / window - cmd[0], ey = sum[1] / window - cmd[1], ez = sum[2] / window - cmd[2];
      sq_lin += ex * ex + ey * ey;
      sq_yaw += ez * ez;
      ++m.velocity_samples;
    }
    if (m.velocity_samples > 0) {
      m.velocity_rms = std::sqrt(sq_lin / m.velocity_samples);
      m.yaw_rate_rms = std::sqrt(sq_yaw / m.velocity_samples);
    }
  }
  if (!cr.max_stance_slip_m && !cr.hip_foot_distance_m) return;
  const model::RobotModel robot(outcome.source_dir + "/models/anymal/anymal.xml");
  model::RobotData data(robot);
  std::array<int, 4> hip{}, contact{};
  for (int leg = 0; leg < 4; ++leg) {
    hip[leg] = mj_name2id(robot.mj(), mjOBJ_JOINT, (std::string(hal::kLegNames[leg]) + "_HFE").c_str());
    contact[leg] = log.Column(std::string("contact_") + hal::kLegNames[leg]);
  }
  const int q0 = log.Column("q_LF_HAA"), px = log.Column("px"), py = log.Column("py"), pz = log.Column("pz");
  std::vector<StanceSlipTracker> slip;
  for (int leg = 0; leg < 4; ++leg) {
    const std::string geom = std::string(hal::kLegNames[leg]) + "_foot";
    const int g = mj_name2id(robot.mj(), mjOBJ_GEOM, geom.c_str());
    if (g < 0) throw std::runtime_error("robot model has no geom " + geom);
    slip.emplace_back(robot.mj()->geom_size[3 * g]);
  }
  m.min_hip_foot_distance = 1e9;
  for (const auto& r : log.rows) {
    model::BaseState base;
    base.p_world_base << r[px], r[py], r[pz];
    base.quat_world_base << r[qw], r[qx], r[qy], r[qz];
    model::Vector12 q, qd = model::Vector12::Zero();
    for (int j = 0; j < hal::kNumJoints; ++j) q[j] = r[q0 + j];
    model::SetState(robot, data, base, q, qd);
    for (int leg = 0; leg < 4; ++leg) {
      const Eigen::Vector3d foot = model::FootPosition(robot, data, leg);
      const Eigen::Vector3d p_hip = Eigen::Map<const Eigen::Vector3d>(data.mj()->xanchor + 3 * hip[leg]);
      const double d = (foot - p_hip).norm();
      // the lower limit is the plan's, for stance legs (eq 4.22-4.33); a swing leg
      // folds below it to clear a riser, reported on its own
      if (r[contact[leg]] > 0.5 && d < m.min_hip_foot_distance) {
        m.min_hip_foot_distance = d;
        m.min_hip_foot_t = r[t];
        m.min_hip_foot_leg = leg;
      }
      if (r[contact[leg]] <= 0.5) m.min_hip_foot_distance_swing = std::min(m.min_hip_foot_distance_swing, d);
      if (d > m.max_hip_foot_distance) {
        m.max_hip_foot_distance = d;
        m.max_hip_foot_t = r[t];
        m.max_hip_foot_leg = leg;
      }
      if (r[contact[leg]] > 0.5) m.max_hip_foot_distance_stance = std::max(m.max_hip_foot_distance_stance, d);
      const Eigen::Matrix3d R_world_foot = Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(
          data.mj()->site_xmat + 9 * robot.foot_site(leg));
      const bool stance = r[contact[leg]] > 0.5 && r[t] >= cr.settle_time_s;
      const StanceSlipTracker::Sample s = slip[leg].Add(stance, foot, R_world_foot);
      if (s.phase_started) ++m.stance_phases;
      if (!s.scored) continue;
      m.max_stance_foot_travel = std::max(m.max_stance_foot_travel, s.travel);
      if (s.slip > m.max_stance_slip) {
        m.max_stance_slip = s.slip;
        m.max_stance_slip_t = r[t];
        m.max_stance_slip_leg = leg;
      }
    }
  }
}

// the estimate against the truth, every walking run; the bounds of criteria.estimator
// as checks (a run without anything to score fails each, saying why)
void EstimatorMetrics(const scenario::Scenario& sc, const RunOutcome& outcome, const Series& log, Metrics& m) {
  const std::string ticks_path = outcome.run_dir + "/controller_ticks.csv";
  const Series ticks = std::filesystem::exists(ticks_path) ? ReadCsv(ticks_path) : Series{};
  m.estimator = ComputeEstimatorAccuracy(log, ticks, sc.criteria.settle_time_s);
  if (std::filesystem::exists(outcome.run_dir + "/map_drift.csv")) {
    const model::RobotModel robot(outcome.source_dir + "/models/anymal/anymal.xml");
    m.map_drift =
        ComputeMapDriftAccuracy(outcome.run_dir, log, ticks, sc.criteria.settle_time_s, model::FootRadius(robot));
  } else {
    m.map_drift.not_scored = "no map_drift.csv (no depth camera)";
  }
  if (!sc.criteria.estimator) return;
  const auto& cr = *sc.criteria.estimator;
  const EstimatorAccuracy& e = m.estimator;
  const auto check = [&](const char* name, double value, const std::optional<double>& limit, bool needs_walking) {
    if (!limit) return;
    if (e.samples == 0) {
      AddCheck(m, name, NAN, *limit, false, "not scored: " + e.not_scored);
      return;
    }
    if (needs_walking && !std::isfinite(value)) {
      char text[96];
      std::snprintf(text, sizeof(text), "not scored: walked %.2f m (< %.1f m)", e.distance_m, kMinDriftDistanceM);
      AddCheck(m, name, NAN, *limit, false, text);
      return;
    }
    AddCheck(m, name, value, *limit, value <= *limit);
  };
  check("estimator_velocity_rms_mps", e.velocity_rms_mps, cr.velocity_rms_max, false);
  check("estimator_roll_pitch_rms_deg", e.roll_pitch_rms_deg, cr.roll_pitch_rms_max_deg, false);
  check("estimator_horizontal_drift_fraction", e.horizontal_drift_fraction, cr.drift_max_fraction, true);
  check("estimator_vertical_drift_fraction", e.vertical_drift_fraction, cr.vertical_drift_max_fraction, true);
  check("estimator_yaw_drift_deg_per_m", e.yaw_drift_deg_per_m, cr.yaw_drift_max_deg_per_m, true);
}

}  // namespace

std::string FormatCheckValue(const Check& check, const char* format) {
  if (!check.text.empty()) return check.text;
  char buf[64];
  std::snprintf(buf, sizeof(buf), format, check.value);
  return buf;
}

std::optional<double> FirstTimeInRegion(const Series& log, const scenario::Criteria::Reach& goal) {
  if (log.rows.empty()) return std::nullopt;
  const int t = log.Column("t"), px = log.Column("px"), py = log.Column("py");
  for (const auto& r : log.rows) {
    if (goal.Contains(r[px], r[py])) return r[t];
  }
  return std::nullopt;
}

StanceSlipTracker::Sample StanceSlipTracker::Add(bool contact, const Eigen::Vector3d& p_world_foot,
                                                 const Eigen::Matrix3d& R_world_foot) {
  Sample s;
  if (!contact) {
    run_ = 0;
    return s;
  }
  ++run_;
  if (run_ < reference_sample_) {
    R_previous_ = R_world_foot;
    return s;
  }
  if (run_ == reference_sample_) {
    p_reference_ = p_world_foot.head<2>();
    rolling_.setZero();
    R_previous_ = R_world_foot;
    s.phase_started = true;
    return s;
  }
  // rolling of the centre about the contact point: r (dtheta x z), dtheta in world axes
  const Eigen::AngleAxisd step(R_world_foot * R_previous_.transpose());
  const Eigen::Vector3d dtheta = step.angle() * step.axis();
  rolling_ += radius_ * Eigen::Vector2d(dtheta.y(), -dtheta.x());
  R_previous_ = R_world_foot;
  const Eigen::Vector2d travel = p_world_foot.head<2>() - p_reference_;
  s.scored = true;
  s.travel = travel.norm();
  s.slip = (travel - rolling_).norm();
  return s;
}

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
    const int px = log.Column("px"), py = log.Column("py");
    m.final_base_xy = {log.rows.back()[px], log.rows.back()[py]};
    m.max_base_x = log.rows.front()[px];
    for (const auto& r : log.rows) m.max_base_x = std::max(m.max_base_x, r[px]);
    if (cr.reach) m.reach_time_s = FirstTimeInRegion(log, *cr.reach);
    const int t = log.Column("t"), z = log.Column("pz"), qw = log.Column("qw"), qx = log.Column("qx"),
              qy = log.Column("qy"), qz = log.Column("qz"), body = log.Column("body_contact");
    for (const auto& r : log.rows) {
      m.simulated_s = r[t];
      m.min_base_height = std::min(m.min_base_height, r[z]);
      m.body_contact_samples += r[body] > 0.5;
      if (r[t] < cr.settle_time_s) continue;
      const common::ZyxAngles angles = common::ZyxFromQuat(r[qw], r[qx], r[qy], r[qz]);
      m.max_tilt_deg_settled =
          std::max({m.max_tilt_deg_settled, std::abs(angles.roll) * kRadToDeg, std::abs(angles.pitch) * kRadToDeg});
      if (cr.base_height_target) {
        m.max_height_error_settled = std::max(m.max_height_error_settled, std::abs(r[z] - *cr.base_height_target));
      }
      sum_height += r[z];
      ++settled;
    }
  }
  m.mean_base_height_settled = settled ? sum_height / settled : 0.0;
  const std::string controller_summary = outcome.run_dir + "/controller_summary.json";
  if (std::filesystem::exists(controller_summary)) {
    const nlohmann::json c = common::ReadJsonFile(controller_summary);
    // a latch the operator ended with `recover` was a trip all the same
    m.safety_latched = c.at("safety_latched").get<bool>() || c.value("recoveries", 0) > 0;
    m.safety_reason = c.at("safety_reason").get<std::string>();
    m.controller_tick_median_us = c.at("tick_median_us").get<double>();
    m.controller_tick_max_us = c.at("tick_max_us").get<double>();
  } else {
    m.safety_reason = "controller summary missing";
  }
  m.real_time_factor = outcome.wall_time_s > 0 ? m.simulated_s / outcome.wall_time_s : 0.0;

  const bool processes_ok = outcome.problem.empty();
  AddCheck(m, "processes_exited_cleanly", processes_ok ? 1 : 0, 1, processes_ok);
  const double period = sc.sim.control_period_s;
  AddCheck(m, "simulated_full_duration", m.simulated_s, sc.duration_s, m.simulated_s >= sc.duration_s - period);
  AddCheck(m, "min_base_height", m.min_base_height, cr.min_base_height, m.min_base_height >= cr.min_base_height);
  if (cr.base_height_target) {
    AddCheck(m, "base_height_error_after_settle", m.max_height_error_settled, cr.base_height_tolerance,
             settled > 0 && m.max_height_error_settled <= cr.base_height_tolerance);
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
  LocomotionMetrics(sc, outcome, log, m);
  if (cr.velocity_tracking) {
    AddCheck(m, "velocity_rms_mps", m.velocity_rms, cr.velocity_tracking->max_rms,
             m.velocity_samples > 0 && m.velocity_rms < cr.velocity_tracking->max_rms);
    AddCheck(m, "yaw_rate_rms_radps", m.yaw_rate_rms, cr.velocity_tracking->max_yaw_rms,
             m.velocity_samples > 0 && m.yaw_rate_rms < cr.velocity_tracking->max_yaw_rms);
  }
  if (cr.max_stance_slip_m) {
    AddCheck(m, "max_stance_slip_m", m.max_stance_slip, *cr.max_stance_slip_m,
             !log.rows.empty() && m.max_stance_slip < *cr.max_stance_slip_m);
  }
  if (cr.hip_foot_distance_m) {
    AddCheck(m, "min_hip_foot_distance_m", m.min_hip_foot_distance, (*cr.hip_foot_distance_m)[0],
             !log.rows.empty() && m.min_hip_foot_distance >= (*cr.hip_foot_distance_m)[0]);
    AddCheck(m, "max_hip_foot_distance_m", m.max_hip_foot_distance, (*cr.hip_foot_distance_m)[1],
             !log.rows.empty() && m.max_hip_foot_distance <= (*cr.hip_foot_distance_m)[1]);
  }
  if (cr.reach) {
    const bool reached = m.reach_time_s.has_value();
    AddCheck(m, "reach_goal_s", reached ? *m.reach_time_s : NAN, cr.reach->by_s,
             reached && *m.reach_time_s <= cr.reach->by_s, reached ? "" : "not reached");
  }
  EstimatorMetrics(sc, outcome, log, m);
  if (outcome.interrupted_by) AddCheck(m, "not_interrupted", 0, 1, false);
  m.passed = std::all_of(m.checks.begin(), m.checks.end(), [](const Check& c) { return c.passed; });
  return m;
}

nlohmann::ordered_json MetricsToJson(const scenario::Scenario& sc, const RunOutcome& o, const Metrics& m) {
  auto checks = nlohmann::ordered_json::object();
  for (const auto& c : m.checks) {
    checks[c.name] = {{"value", c.text.empty() ? nlohmann::ordered_json(c.value) : nlohmann::ordered_json(c.text)},
                      {"limit", c.limit},
                      {"passed", c.passed}};
  }
  auto faults = nlohmann::ordered_json::array();
  for (const auto& f : o.injected_faults) {
    faults.push_back({{"fault", f.fault}, {"process", f.process}, {"scheduled_s", f.scheduled_s}, {"at_s", f.at_s}});
  }
  nlohmann::ordered_json j;
  j["scenario"] = sc.name;
  j["hal"] = o.hal;
  j["blind"] = o.blind;
  j["passed"] = m.passed;
  j["interrupted"] = o.interrupted_by != 0;
  j["interrupt_signal"] = o.interrupted_by ? SignalName(o.interrupted_by) : "";
  j["problem"] = o.problem;
  j["injected_faults"] = faults;
  j["simulated_s"] = m.simulated_s;
  j["wall_time_s"] = o.wall_time_s;
  j["real_time_factor"] = m.real_time_factor;
  j["min_base_height_m"] = m.min_base_height;
  j["mean_base_height_settled_m"] = m.mean_base_height_settled;
  j["max_height_error_settled_m"] = m.max_height_error_settled;
  j["max_tilt_deg_settled"] = m.max_tilt_deg_settled;
  j["body_contact_samples"] = m.body_contact_samples;
  j["safety_latched"] = m.safety_latched;
  j["safety_reason"] = m.safety_reason;
  j["velocity_rms_mps"] = m.velocity_rms;
  j["yaw_rate_rms_radps"] = m.yaw_rate_rms;
  j["max_stance_slip_m"] = m.max_stance_slip;
  j["max_stance_slip_t_s"] = m.max_stance_slip_t;
  j["max_stance_slip_leg"] = m.max_stance_slip_leg;
  j["min_hip_foot_t_s"] = m.min_hip_foot_t;
  j["min_hip_foot_leg"] = m.min_hip_foot_leg;
  j["max_hip_foot_t_s"] = m.max_hip_foot_t;
  j["max_hip_foot_leg"] = m.max_hip_foot_leg;
  j["stance_phases"] = m.stance_phases;
  j["max_stance_foot_travel_m"] = m.max_stance_foot_travel;
  j["min_hip_foot_distance_m"] = m.min_hip_foot_distance;
  j["max_hip_foot_distance_m"] = m.max_hip_foot_distance;
  j["max_hip_foot_distance_stance_m"] = m.max_hip_foot_distance_stance;
  j["min_hip_foot_distance_swing_m"] = m.min_hip_foot_distance_swing;
  j["reach_time_s"] = m.reach_time_s ? nlohmann::ordered_json(*m.reach_time_s) : nlohmann::ordered_json(nullptr);
  j["final_base_xy_m"] = {m.final_base_xy[0], m.final_base_xy[1]};
  j["max_base_x_m"] = m.max_base_x;
  const EstimatorAccuracy& e = m.estimator;
  if (e.samples > 0) {
    j["estimator"] = {{"from_s", e.from_s},
                      {"to_s", e.to_s},
                      {"samples", e.samples},
                      {"distance_m", e.distance_m},
                      {"velocity_rms_mps", e.velocity_rms_mps},
                      {"horizontal_velocity_rms_mps", e.horizontal_velocity_rms_mps},
                      {"roll_pitch_rms_deg", e.roll_pitch_rms_deg},
                      {"roll_pitch_max_deg", e.roll_pitch_max_deg},
                      {"horizontal_drift_m", e.horizontal_drift_m},
                      {"vertical_drift_m", e.vertical_drift_m},
                      {"yaw_drift_deg", e.yaw_drift_deg},
                      {"horizontal_drift_fraction", e.horizontal_drift_fraction},
                      {"vertical_drift_fraction", e.vertical_drift_fraction},
                      {"yaw_drift_deg_per_m", e.yaw_drift_deg_per_m}};
  } else {
    j["estimator"] = {{"not_scored", e.not_scored}};
  }
  const MapDriftAccuracy& d = m.map_drift;
  if (d.not_scored.empty()) {
    j["map_drift"] = {{"correction", d.correction},
                      {"foot_samples", d.foot_samples},
                      {"foot_map_error_rms_m", d.foot_map_error_rms_m},
                      {"foot_map_error_mean_m", d.foot_map_error_mean_m},
                      {"foot_map_error_max_m", d.foot_map_error_max_m},
                      {"footholds", d.footholds},
                      {"foothold_height_error_rms_m", d.foothold_height_error_rms_m},
                      {"foothold_height_error_mean_m", d.foothold_height_error_mean_m},
                      {"foothold_height_error_max_m", d.foothold_height_error_max_m},
                      {"final_offset_m", d.final_offset_m}};
  } else {
    j["map_drift"] = {{"not_scored", d.not_scored}};
  }
  j["controller_tick_median_us"] = m.controller_tick_median_us;
  j["controller_tick_max_us"] = m.controller_tick_max_us;
  j["sim_pid"] = o.sim.pid;
  j["sim_exit_code"] = o.sim.exit_code;
  j["sim_signal"] = o.sim.signal ? SignalName(o.sim.signal) : "";
  j["controller_pid"] = o.controller.pid;
  j["controller_exit_code"] = o.controller.exit_code;
  j["controller_signal"] = o.controller.signal ? SignalName(o.controller.signal) : "";
  j["checks"] = checks;
  return j;
}

}  // namespace stride::runner
