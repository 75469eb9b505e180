#include "app/controller_config.h"

#include <algorithm>
#include <cmath>

#include "config/strict_yaml.h"

namespace stride::app {
namespace {

using config::StrictMap;

void CheckLimits(const StrictMap& m, const std::string& key, const std::array<double, 2>& l) {
  if (!(l[0] < l[1])) m.Fail(key, "'" + m.path() + "." + key + "' must be [min, max] with min < max");
}

// configured gains the safety layer would clamp are a configuration error
void CheckGains(const StrictMap& m, const std::string& key, const std::array<double, 3>& gains, double max,
                const std::string& max_key) {
  for (int i = 0; i < 3; ++i) {
    if (gains[i] > max) {
      m.Fail(key, "entry " + std::to_string(i) + " of '" + m.path() + "." + key +
                      "' = " + config::FormatNumber(gains[i]) + " must be <= safety." + max_key + " = " +
                      config::FormatNumber(max));
    }
  }
}

}  // namespace

ControllerConfig LoadControllerConfig(const std::string& path) {
  using config::Closed;
  using config::NonNegative;
  using config::OpenClosed;
  using config::Positive;
  const StrictMap root(config::LoadYamlFile(path), path, "");
  ControllerConfig c;
  c.model = root.Required<std::string>("model");
  c.control_rate_hz = root.RequiredNumber("control_rate_hz", OpenClosed(0, 10000));
  {
    const StrictMap m = root.Map("hal");
    c.hal.connect_timeout_s = m.RequiredNumber("connect_timeout_s", OpenClosed(0, 3600));
    c.hal.state_timeout_s = m.RequiredNumber("state_timeout_s", OpenClosed(0, 60));
    m.Finish();
  }
  {
    const StrictMap m = root.Map("estimation");
    c.estimation.estimator = m.Required<std::string>("estimator");
    if (c.estimation.estimator != "ground_truth" && c.estimation.estimator != "ekf") {
      m.Fail("estimator", "'estimation.estimator' is '" + c.estimation.estimator + "': must be ground_truth or ekf");
    }
    c.estimation.ekf_config = m.Required<std::string>("ekf_config");
    m.Finish();
  }
  {
    const StrictMap m = root.Map("stand");
    c.stand.nominal_keyframe = m.Required<std::string>("nominal_keyframe");
    c.stand.duration_s = m.RequiredNumber("duration_s", OpenClosed(0, 60));
    c.stand.kp = m.RequiredArray<3>("kp", NonNegative());
    c.stand.kd = m.RequiredArray<3>("kd", NonNegative());
    c.stand.gravity_compensation = m.Required<bool>("gravity_compensation");
    m.Finish();
  }
  {
    const StrictMap m = root.Map("safety");
    c.safety.max_tilt_rad = m.RequiredNumber("max_tilt_rad", OpenClosed(0, M_PI / 2));
    c.safety.torque_limit = m.RequiredNumber("torque_limit", Positive());
    c.safety.kd_damping = m.RequiredNumber("kd_damping", Positive());
    c.safety.haa_limits = m.RequiredArray<2>("haa_limits", Closed(-M_PI, M_PI));
    c.safety.hfe_limits = m.RequiredArray<2>("hfe_limits", Closed(-M_PI, M_PI));
    c.safety.kfe_limits = m.RequiredArray<2>("kfe_limits", Closed(-M_PI, M_PI));
    CheckLimits(m, "haa_limits", c.safety.haa_limits);
    CheckLimits(m, "hfe_limits", c.safety.hfe_limits);
    CheckLimits(m, "kfe_limits", c.safety.kfe_limits);
    c.safety.joint_limit_margin = m.RequiredNumber("joint_limit_margin", Closed(0, 1));
    c.safety.joint_velocity_limits = m.RequiredArray<3>("joint_velocity_limits", OpenClosed(0, 50));
    c.safety.joint_velocity_margin = m.RequiredNumber("joint_velocity_margin", Closed(0, 50));
    c.safety.max_kp = m.RequiredNumber("max_kp", OpenClosed(0, 10000));
    c.safety.max_kd = m.RequiredNumber("max_kd", OpenClosed(0, 1000));
    c.safety.imu_quat_norm_tolerance = m.RequiredNumber("imu_quat_norm_tolerance", Closed(1e-6, 0.5));
    c.safety.max_gyro_rate = m.RequiredNumber("max_gyro_rate", OpenClosed(0, 100));
    c.safety.base_collapse_fraction = m.RequiredNumber("base_collapse_fraction", config::Open(0, 1));
    c.safety.base_collapse_time_s = m.RequiredNumber("base_collapse_time_s", Closed(0, 10));
    m.Finish();
    const StrictMap stand = root.Map("stand");
    CheckGains(stand, "kp", c.stand.kp, c.safety.max_kp, "max_kp");
    CheckGains(stand, "kd", c.stand.kd, c.safety.max_kd, "max_kd");
  }
  {
    const StrictMap m = root.Map("timing");
    auto& t = c.timing;
    t.max_state_gap_s = m.RequiredNumber("max_state_gap_s", OpenClosed(0, 1));
    t.max_drive_damping_s = m.RequiredNumber("max_drive_damping_s", OpenClosed(0, 1));
    t.start_grace_ticks = m.RequiredInt("start_grace_ticks", 0, 10000);
    t.tick_overrun_s = m.RequiredNumber("tick_overrun_s", OpenClosed(0, 1));
    t.max_consecutive_overruns = m.RequiredInt("max_consecutive_overruns", 1, 10000);
    t.max_tick_s = m.RequiredNumber("max_tick_s", OpenClosed(0, 10));
    t.max_plan_age_s = m.RequiredNumber("max_plan_age_s", OpenClosed(0, 10));
    m.Finish();
  }
  {
    const StrictMap m = root.Map("recovery");
    auto& r = c.recovery;
    r.max_tilt_rad = m.RequiredNumber("max_tilt_rad", OpenClosed(0, M_PI / 2));
    r.max_joint_velocity = m.RequiredNumber("max_joint_velocity", OpenClosed(0, 50));
    r.feedforward_ramp_s = m.RequiredNumber("feedforward_ramp_s", Closed(0, 60));
    m.Finish();
  }
  {
    const StrictMap m = root.Map("perception");
    c.perception.config = m.Required<std::string>("config");
    c.perception.process_every_n_frames = m.RequiredInt("process_every_n_frames", 1, 1000);
    c.perception.map_forward_offset_m = m.RequiredNumber("map_forward_offset_m", Closed(-5, 5));
    c.perception.write_outputs = m.Required<bool>("write_outputs");
    c.perception.use_map = m.Required<bool>("use_map");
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
      l.gaits.push_back(gaits[i].Scalar());
    }
    if (l.gaits.empty()) m.Fail("gaits", "'locomotion.gaits' must name at least one gait");
    l.motion_config = m.Required<std::string>("motion_config");
    l.torso_config = m.Required<std::string>("torso_config");
    l.foothold_config = m.Required<std::string>("foothold_config");
    l.swing_config = m.Required<std::string>("swing_config");
    l.wbc_config = m.Required<std::string>("wbc_config");
    l.contact_config = m.Required<std::string>("contact_config");
    l.replan_every_n_ticks = m.RequiredInt("replan_every_n_ticks", 1, 10000);
    l.stand_hold_s = m.RequiredNumber("stand_hold_s", Closed(0, 60));
    l.height_offset_m = m.RequiredNumber("height_offset_m", Closed(-0.15, 0.15));
    l.max_swing_reach_m = m.RequiredNumber("max_swing_reach_m", config::Open(0.3, 0.7));
    l.unload_time_s = m.RequiredNumber("unload_time_s", Closed(0, 1));
    l.load_time_s = m.RequiredNumber("load_time_s", Closed(0, 1));
    l.max_acceleration = m.RequiredNumber("max_acceleration", Positive());
    l.max_yaw_acceleration = m.RequiredNumber("max_yaw_acceleration", Positive());
    l.command_velocity_limits = m.RequiredArray<3>("command_velocity_limits", OpenClosed(0, 5));
    l.swing_kp = m.RequiredArray<3>("swing_kp", NonNegative());
    l.swing_kd = m.RequiredArray<3>("swing_kd", NonNegative());
    l.stance_kp = m.RequiredArray<3>("stance_kp", NonNegative());
    l.stance_kd = m.RequiredArray<3>("stance_kd", NonNegative());
    CheckGains(m, "swing_kp", l.swing_kp, c.safety.max_kp, "max_kp");
    CheckGains(m, "swing_kd", l.swing_kd, c.safety.max_kd, "max_kd");
    CheckGains(m, "stance_kp", l.stance_kp, c.safety.max_kp, "max_kp");
    CheckGains(m, "stance_kd", l.stance_kd, c.safety.max_kd, "max_kd");
    m.Finish();
  }
  {
    const StrictMap m = root.Map("command_socket");
    auto& k = c.command_socket;
    k.max_clients = m.RequiredInt("max_clients", 1, 64);
    k.idle_timeout_s = m.RequiredNumber("idle_timeout_s", OpenClosed(0, 86400));
    k.reply_buffer_bytes = m.RequiredInt("reply_buffer_bytes", 1024, 16777216);
    k.max_lines_per_s = m.RequiredNumber("max_lines_per_s", Closed(1, 1e6));
    m.Finish();
  }
  root.Finish();
  return c;
}

void CheckAgainstModel(const std::string& path, const ControllerConfig& config, double drive_torque_limit,
                       const std::vector<std::string>& keyframes) {
  const StrictMap root(config::LoadYamlFile(path), path, "");
  if (config.safety.torque_limit > drive_torque_limit) {
    const StrictMap m = root.Map("safety");
    m.Fail("torque_limit", "'safety.torque_limit' = " + config::FormatNumber(config.safety.torque_limit) +
                               " N m must be <= the drives' limit " + config::FormatNumber(drive_torque_limit) +
                               " N m (the model's actuators)");
  }
  if (std::find(keyframes.begin(), keyframes.end(), config.stand.nominal_keyframe) == keyframes.end()) {
    std::string known;
    for (const auto& k : keyframes) known += (known.empty() ? "" : ", ") + k;
    root.Map("stand").Fail("nominal_keyframe", "'stand.nominal_keyframe' '" + config.stand.nominal_keyframe +
                                                   "' is not a keyframe of the model (known: " + known + ")");
  }
}

command::CommandLimits CommandLimitsOf(const LocomotionSettings& settings) {
  return {settings.gaits, settings.command_velocity_limits};
}

}  // namespace stride::app
