#include "app/controller_config.h"

#include <cmath>

#include "config/strict_yaml.h"

namespace stride::app {
namespace {

using config::StrictMap;

void CheckLimits(const StrictMap& m, const std::string& key, const std::array<double, 2>& l) {
  if (!(l[0] < l[1])) m.Fail(key, "'" + m.path() + "." + key + "' must be [min, max] with min < max");
}

}  // namespace

ControllerConfig LoadControllerConfig(const std::string& path) {
  const StrictMap root(config::LoadYamlFile(path), path, "");
  ControllerConfig c;
  c.model = root.Required<std::string>("model");
  c.control_rate_hz = root.Required<double>("control_rate_hz");
  if (!(c.control_rate_hz > 0 && c.control_rate_hz <= 10000)) {
    root.Fail("control_rate_hz", "'control_rate_hz' must be in (0, 10000]");
  }
  {
    const StrictMap m = root.Map("hal");
    c.hal.connect_timeout_s = m.Required<double>("connect_timeout_s");
    c.hal.state_timeout_s = m.Required<double>("state_timeout_s");
    if (c.hal.state_timeout_s <= 0) m.Fail("state_timeout_s", "'hal.state_timeout_s' must be positive");
    m.Finish();
  }
  {
    const StrictMap m = root.Map("stand");
    c.stand.nominal_keyframe = m.Required<std::string>("nominal_keyframe");
    c.stand.duration_s = m.Required<double>("duration_s");
    if (c.stand.duration_s <= 0) m.Fail("duration_s", "'stand.duration_s' must be positive");
    c.stand.kp = m.RequiredArray<3>("kp");
    c.stand.kd = m.RequiredArray<3>("kd");
    c.stand.gravity_compensation = m.Required<bool>("gravity_compensation");
    m.Finish();
  }
  {
    const StrictMap m = root.Map("safety");
    c.safety.max_tilt_rad = m.Required<double>("max_tilt_rad");
    c.safety.torque_limit = m.Required<double>("torque_limit");
    c.safety.kd_damping = m.Required<double>("kd_damping");
    c.safety.haa_limits = m.RequiredArray<2>("haa_limits");
    c.safety.hfe_limits = m.RequiredArray<2>("hfe_limits");
    c.safety.kfe_limits = m.RequiredArray<2>("kfe_limits");
    CheckLimits(m, "haa_limits", c.safety.haa_limits);
    CheckLimits(m, "hfe_limits", c.safety.hfe_limits);
    CheckLimits(m, "kfe_limits", c.safety.kfe_limits);
    c.safety.joint_limit_margin = m.Required<double>("joint_limit_margin");
    m.Finish();
  }
  {
    const StrictMap m = root.Map("timing");
    auto& t = c.timing;
    t.max_state_gap_s = m.Required<double>("max_state_gap_s");
    t.max_drive_damping_s = m.Required<double>("max_drive_damping_s");
    t.start_grace_ticks = m.Required<int>("start_grace_ticks");
    t.tick_overrun_s = m.Required<double>("tick_overrun_s");
    t.max_consecutive_overruns = m.Required<int>("max_consecutive_overruns");
    t.max_tick_s = m.Required<double>("max_tick_s");
    const auto positive_below = [&](const char* key, double value, double max) {
      if (!(value > 0 && value <= max)) {
        m.Fail(key, std::string("'timing.") + key + "' must be in (0, " + std::to_string(max) + "] s");
      }
    };
    positive_below("max_state_gap_s", t.max_state_gap_s, 1.0);
    positive_below("max_drive_damping_s", t.max_drive_damping_s, 1.0);
    positive_below("tick_overrun_s", t.tick_overrun_s, 1.0);
    positive_below("max_tick_s", t.max_tick_s, 10.0);
    if (!(t.start_grace_ticks >= 0 && t.start_grace_ticks <= 10000)) {
      m.Fail("start_grace_ticks", "'timing.start_grace_ticks' must be in [0, 10000]");
    }
    if (!(t.max_consecutive_overruns >= 1 && t.max_consecutive_overruns <= 10000)) {
      m.Fail("max_consecutive_overruns", "'timing.max_consecutive_overruns' must be in [1, 10000]");
    }
    m.Finish();
  }
  {
    const StrictMap m = root.Map("perception");
    c.perception.config = m.Required<std::string>("config");
    c.perception.process_every_n_frames = m.Required<int>("process_every_n_frames");
    if (c.perception.process_every_n_frames < 1) {
      m.Fail("process_every_n_frames", "'perception.process_every_n_frames' must be at least 1");
    }
    c.perception.map_forward_offset_m = m.Required<double>("map_forward_offset_m");
    c.perception.write_outputs = m.Required<bool>("write_outputs");
    m.Finish();
  }
  {
    const StrictMap m = root.Map("locomotion");
    auto& l = c.locomotion;
    l.gait_dir = m.Required<std::string>("gait_dir");
    l.gaits.clear();
    const YAML::Node gaits = m.Sequence("gaits");
    for (size_t i = 0; i < gaits.size(); ++i) {
      if (!gaits[i].IsScalar()) m.Fail("gaits", "'locomotion.gaits' must be a list of gait names");
      l.gaits.push_back(gaits[i].as<std::string>());
    }
    if (l.gaits.empty()) m.Fail("gaits", "'locomotion.gaits' must name at least one gait");
    l.motion_config = m.Required<std::string>("motion_config");
    l.torso_config = m.Required<std::string>("torso_config");
    l.foothold_config = m.Required<std::string>("foothold_config");
    l.swing_config = m.Required<std::string>("swing_config");
    l.wbc_config = m.Required<std::string>("wbc_config");
    l.replan_every_n_ticks = m.Required<int>("replan_every_n_ticks");
    if (l.replan_every_n_ticks < 1) m.Fail("replan_every_n_ticks", "'locomotion.replan_every_n_ticks' must be at least 1");
    l.stand_hold_s = m.Required<double>("stand_hold_s");
    l.height_offset_m = m.Required<double>("height_offset_m");
    l.max_swing_reach_m = m.Required<double>("max_swing_reach_m");
    if (!(l.max_swing_reach_m > 0.3 && l.max_swing_reach_m < 0.7)) {
      m.Fail("max_swing_reach_m", "'locomotion.max_swing_reach_m' must be in (0.3, 0.7) m");
    }
    if (std::abs(l.height_offset_m) > 0.15) m.Fail("height_offset_m", "'locomotion.height_offset_m' must be within +-0.15 m");
    l.max_acceleration = m.Required<double>("max_acceleration");
    l.max_yaw_acceleration = m.Required<double>("max_yaw_acceleration");
    if (!(l.max_acceleration > 0 && l.max_yaw_acceleration > 0)) {
      m.Fail("max_acceleration", "'locomotion.max_acceleration' and 'max_yaw_acceleration' must be positive");
    }
    l.command_velocity_limits = m.RequiredArray<3>("command_velocity_limits");
    for (const double limit : l.command_velocity_limits) {
      if (!(limit > 0 && std::isfinite(limit))) {
        m.Fail("command_velocity_limits",
               "'locomotion.command_velocity_limits' must be three positive numbers [vx m/s, vy m/s, yaw rate rad/s]");
      }
    }
    l.swing_kp = m.RequiredArray<3>("swing_kp");
    l.swing_kd = m.RequiredArray<3>("swing_kd");
    l.stance_kp = m.RequiredArray<3>("stance_kp");
    l.stance_kd = m.RequiredArray<3>("stance_kd");
    m.Finish();
  }
  root.Finish();
  return c;
}

command::CommandLimits CommandLimitsOf(const LocomotionSettings& settings) {
  return {settings.gaits, settings.command_velocity_limits};
}

}  // namespace stride::app
