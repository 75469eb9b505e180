#include "swing/swing_trajectory.h"

#include <cmath>
#include <limits>
#include <stdexcept>

namespace stride::swing {
namespace {

void Require(bool condition, const std::string& message) {
  if (!condition) throw std::invalid_argument("swing config: " + message);
}

SwingConfig ReadRoot(const YAML::Node& root, const std::string& file) {
  config::StrictMap top(root, file, "");
  SwingConfig c = ReadSwingConfig(top.Map("swing"));
  top.Finish();
  return c;
}

}  // namespace

const char* ToString(SwingStatus status) {
  switch (status) {
    case SwingStatus::kOk: return "ok";
    case SwingStatus::kNotConfigured: return "not_configured";
    case SwingStatus::kNotStarted: return "not_started";
    case SwingStatus::kInvalidInput: return "invalid_input";
    case SwingStatus::kFrozen: return "frozen";
  }
  return "unknown";
}

void Validate(const SwingConfig& c) {
  Require(std::isfinite(c.apex_height_m) && c.apex_height_m >= 0.0, "apex_height_m must be >= 0");
  Require(c.apex_phase >= 0.2 && c.apex_phase <= 0.8, "apex_phase must be in [0.2, 0.8]");
  Require(std::isfinite(c.clearance_margin_m) && c.clearance_margin_m >= 0.0, "clearance_margin_m must be >= 0");
  Require(std::isfinite(c.retarget_freeze_time_s) && c.retarget_freeze_time_s >= 0.0,
          "retarget_freeze_time_s must be >= 0");
  Require(std::isfinite(c.min_ascent_replan_time_s) && c.min_ascent_replan_time_s >= 0.0,
          "min_ascent_replan_time_s must be >= 0");
  Require(std::isfinite(c.lift_phase) && c.lift_phase >= 0.0 && c.lift_phase <= 0.45,
          "lift_phase must be in [0, 0.45]");
  Require(std::isfinite(c.descend_phase) && c.descend_phase >= 0.0 && c.descend_phase <= 0.45,
          "descend_phase must be in [0, 0.45]");
  Require(std::isfinite(c.terrain_step_m) && c.terrain_step_m >= 0.0, "terrain_step_m must be >= 0");
  Require(std::isfinite(c.extension_speed_mps) && c.extension_speed_mps >= 0.0 && c.extension_speed_mps <= 2.0,
          "extension_speed_mps must be in [0, 2]");
  Require(std::isfinite(c.max_extension_m) && c.max_extension_m >= 0.0 && c.max_extension_m <= 0.3,
          "max_extension_m must be in [0, 0.3]");
}

SwingConfig ReadSwingConfig(const config::StrictMap& m) {
  SwingConfig c;
  c.apex_height_m = m.RequiredNumber("apex_height_m", config::Closed(0, 1));
  c.apex_phase = m.RequiredNumber("apex_phase", config::Closed(0.2, 0.8));
  c.clearance_margin_m = m.RequiredNumber("clearance_margin_m", config::Closed(0, 1));
  c.retarget_freeze_time_s = m.RequiredNumber("retarget_freeze_time_s", config::Closed(0, 1));
  c.min_ascent_replan_time_s = m.RequiredNumber("min_ascent_replan_time_s", config::Closed(0, 1));
  c.lift_phase = m.RequiredNumber("lift_phase", config::Closed(0, 0.45));
  c.descend_phase = m.RequiredNumber("descend_phase", config::Closed(0, 0.45));
  c.terrain_step_m = m.RequiredNumber("terrain_step_m", config::Closed(0, 1));
  c.extension_speed_mps = m.RequiredNumber("extension_speed_mps", config::Closed(0, 2));
  c.max_extension_m = m.RequiredNumber("max_extension_m", config::Closed(0, 0.3));
  m.Finish();
  m.CheckValid([&] { Validate(c); });
  return c;
}

SwingConfig LoadSwingConfigFile(const std::string& path) { return ReadRoot(config::LoadYamlFile(path), path); }

SwingConfig LoadSwingConfigString(const std::string& yaml, const std::string& name) {
  return ReadRoot(config::LoadYamlString(yaml, name), name);
}

void SwingTrajectory::Configure(const SwingConfig& config) {
  Validate(config);
  config_ = config;
  configured_ = true;
  started_ = false;
}

double SwingTrajectory::TerrainHeight(const Eigen::Vector2d& p_world_from, const Eigen::Vector3d& p_world_target,
                                      const SwingClearance* clearance) {
  return clearance != nullptr ? clearance->MaxTerrainHeight(p_world_from, p_world_target.head<2>())
                              : std::numeric_limits<double>::quiet_NaN();
}

double SwingTrajectory::ApexHeight(const Eigen::Vector3d& p_world_target, double h_terrain) const {
  // known terrain (it covers the target): the margin over it, and the normal lift
  if (std::isfinite(h_terrain)) {
    return std::max(p_world_liftoff_.z() + config_.apex_height_m, h_terrain + config_.clearance_margin_m);
  }
  return std::max(p_world_liftoff_.z(), p_world_target.z()) + config_.apex_height_m;
}

double SwingTrajectory::ApexAcceleration(double z_apex, double z_target) const {
  const double bump = std::max(z_apex - std::max(p_world_liftoff_.z(), z_target), 0.0);
  return -24.0 * bump / (duration_s_ * duration_s_);
}

void SwingTrajectory::ChooseHorizontalWindow(const Eigen::Vector3d& p_world_target, double h_terrain) {
  t_h0_s_ = 0.0;
  t_h1_s_ = duration_s_;
  if (!std::isfinite(h_terrain)) return;
  if (h_terrain - p_world_liftoff_.z() > config_.terrain_step_m) t_h0_s_ = config_.lift_phase * duration_s_;
  if (h_terrain - p_world_target.z() > config_.terrain_step_m) t_h1_s_ = (1.0 - config_.descend_phase) * duration_s_;
}

SwingStatus SwingTrajectory::Start(const Eigen::Vector3d& p_world_liftoff, const Eigen::Vector3d& p_world_target,
                                   double duration_s, const SwingClearance* clearance) {
  if (!configured_) return SwingStatus::kNotConfigured;
  if (!p_world_liftoff.allFinite() || !p_world_target.allFinite() || !std::isfinite(duration_s) || duration_s <= 0.0) {
    return SwingStatus::kInvalidInput;
  }
  p_world_liftoff_ = p_world_liftoff;
  p_world_target_ = p_world_target;
  duration_s_ = duration_s;
  t_apex_s_ = config_.apex_phase * duration_s;
  const double h_terrain = TerrainHeight(p_world_liftoff.head<2>(), p_world_target, clearance);
  z_apex_m_ = ApexHeight(p_world_target, h_terrain);
  a_apex_ = ApexAcceleration(z_apex_m_, p_world_target.z());

  ChooseHorizontalWindow(p_world_target, h_terrain);
  const ScalarState rest_x{p_world_liftoff.x(), 0.0, 0.0};
  const ScalarState rest_y{p_world_liftoff.y(), 0.0, 0.0};
  x_ = Quintic(t_h0_s_, t_h1_s_ - t_h0_s_, rest_x, {p_world_target.x(), 0.0, 0.0});
  y_ = Quintic(t_h0_s_, t_h1_s_ - t_h0_s_, rest_y, {p_world_target.y(), 0.0, 0.0});
  const ScalarState apex{z_apex_m_, 0.0, a_apex_};
  ascent_ = Quintic(0.0, t_apex_s_, {p_world_liftoff.z(), 0.0, 0.0}, apex);
  descent_ = Quintic(t_apex_s_, duration_s - t_apex_s_, apex, {p_world_target.z(), 0.0, 0.0});
  started_ = true;
  return SwingStatus::kOk;
}

SwingStatus SwingTrajectory::Retarget(double t_s, const Eigen::Vector3d& p_world_target,
                                      const SwingClearance* clearance) {
  if (!configured_) return SwingStatus::kNotConfigured;
  if (!started_) return SwingStatus::kNotStarted;
  if (!p_world_target.allFinite() || !std::isfinite(t_s)) return SwingStatus::kInvalidInput;
  const double t = std::max(t_s, 0.0);
  if (t >= duration_s_ - config_.retarget_freeze_time_s) return SwingStatus::kFrozen;

  const SwingState now = Evaluate(t);
  const double remaining = duration_s_ - t;
  p_world_target_ = p_world_target;
  const bool replan_apex = t < t_apex_s_ - config_.min_ascent_replan_time_s;
  // before t_h0 the foot still rests at the lift-off, so one query serves both uses
  const double h_terrain = replan_apex || t < t_h0_s_
                               ? TerrainHeight(now.p_world_foot.head<2>(), p_world_target, clearance)
                               : std::numeric_limits<double>::quiet_NaN();

  // horizontal: current state -> target at rest at t_h1 (before t_h0: the window is chosen
  // anew, and if it still starts later, the motion is re-planned from the lift-off at
  // rest; in the last freeze time of the window the horizontal target stays)
  if (t < t_h0_s_) ChooseHorizontalWindow(p_world_target, h_terrain);
  if (t < t_h0_s_) {
    x_ = Quintic(t_h0_s_, t_h1_s_ - t_h0_s_, {p_world_liftoff_.x(), 0.0, 0.0}, {p_world_target.x(), 0.0, 0.0});
    y_ = Quintic(t_h0_s_, t_h1_s_ - t_h0_s_, {p_world_liftoff_.y(), 0.0, 0.0}, {p_world_target.y(), 0.0, 0.0});
  } else if (t < t_h1_s_ - config_.retarget_freeze_time_s) {
    x_ = Quintic(t, t_h1_s_ - t, {now.p_world_foot.x(), now.v_world_foot.x(), now.a_world_foot.x()},
                 {p_world_target.x(), 0.0, 0.0});
    y_ = Quintic(t, t_h1_s_ - t, {now.p_world_foot.y(), now.v_world_foot.y(), now.a_world_foot.y()},
                 {p_world_target.y(), 0.0, 0.0});
  } else {
    p_world_target_.x() = x_.Evaluate(t_h1_s_).p;
    p_world_target_.y() = y_.Evaluate(t_h1_s_).p;
  }

  // vertical
  const ScalarState z_now{now.p_world_foot.z(), now.v_world_foot.z(), now.a_world_foot.z()};
  const ScalarState touch_down{p_world_target.z(), 0.0, 0.0};
  if (replan_apex) {
    z_apex_m_ = ApexHeight(p_world_target, h_terrain);
    a_apex_ = ApexAcceleration(z_apex_m_, p_world_target.z());
    const ScalarState apex{z_apex_m_, 0.0, a_apex_};
    ascent_ = Quintic(t, t_apex_s_ - t, z_now, apex);
    descent_ = Quintic(t_apex_s_, duration_s_ - t_apex_s_, apex, touch_down);
  } else if (t < t_apex_s_) {
    // keep the ascent; the descent starts from its end state
    descent_ = Quintic(t_apex_s_, duration_s_ - t_apex_s_, ascent_.Evaluate(t_apex_s_), touch_down);
  } else {
    descent_ = Quintic(t, remaining, z_now, touch_down);
  }
  return SwingStatus::kOk;
}

SwingState SwingTrajectory::Evaluate(double t_s) const {
  SwingState out;
  if (!started_) return out;
  const double t = std::clamp(t_s, 0.0, duration_s_);
  const double t_h = std::clamp(t, t_h0_s_, t_h1_s_);  // the horizontal quintic rests outside its window
  const ScalarState x = x_.Evaluate(t_h);
  const ScalarState y = y_.Evaluate(t_h);
  const ScalarState z = t < descent_.t0() ? ascent_.Evaluate(t) : descent_.Evaluate(t);
  out.p_world_foot = {x.p, y.p, z.p};
  out.v_world_foot = {x.v, y.v, z.v};
  out.a_world_foot = {x.a, y.a, z.a};
  return out;
}

SwingState SwingTrajectory::EvaluateExtension(double t_extension_s) const {
  SwingState out;
  if (!started_) return out;
  const double t = std::max(t_extension_s, 0.0);
  const double depth = config_.extension_speed_mps * t;
  out.p_world_foot = p_world_target_;
  if (depth < config_.max_extension_m) {
    out.p_world_foot.z() -= depth;
    out.v_world_foot.z() = -config_.extension_speed_mps;
  } else {
    out.p_world_foot.z() -= config_.max_extension_m;
  }
  return out;
}

}  // namespace stride::swing
