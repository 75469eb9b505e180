#include "scenarios/parser/scenario.h"

#include <filesystem>

#include "config/strict_yaml.h"

namespace stride::scenario {
namespace {

using config::StrictMap;

InitialPose ReadInitial(const StrictMap& m) {
  InitialPose p;
  p.keyframe = m.Required<std::string>("keyframe");
  if (m.Has("position")) {
    const auto xy = m.RequiredVector("position", 2);
    p.position = {xy[0], xy[1]};
  } else {
    m.Allow("position");
  }
  p.yaw_deg = m.Optional<double>("yaw_deg", 0.0);
  m.Finish();
  return p;
}

SimOptions ReadSim(const StrictMap& m) {
  SimOptions s;
  const auto mode = m.Optional<std::string>("mode", hal::ToString(s.mode));
  if (mode == "lockstep") {
    s.mode = hal::SyncMode::kLockstep;
  } else if (mode == "realtime") {
    s.mode = hal::SyncMode::kRealtime;
  } else {
    m.Fail("mode", "'sim.mode' must be lockstep or realtime, not '" + mode + "'");
  }
  s.control_period_s = m.Optional<double>("control_period_s", s.control_period_s);
  s.physics_substeps = m.Optional<int>("physics_substeps", s.physics_substeps);
  if (s.control_period_s <= 0 || s.physics_substeps < 1) {
    m.Fail("", "'sim': control_period_s must be positive and physics_substeps at least 1");
  }
  s.controller_timeout_s = m.Optional<double>("controller_timeout_s", s.controller_timeout_s);
  s.startup_timeout_s = m.Optional<double>("startup_timeout_s", s.startup_timeout_s);
  s.after_controller_loss_s =
      m.Optional<double>("after_controller_loss_s", s.after_controller_loss_s);
  if (m.Has("kinematic_base")) {
    const StrictMap k = m.Map("kinematic_base");
    KinematicBaseMotion motion;
    motion.start_s = k.Required<double>("start_s");
    motion.duration_s = k.Required<double>("duration_s");
    const auto v = k.RequiredVector("velocity", 2);
    motion.velocity = {v[0], v[1]};
    k.Finish();
    s.kinematic_base = motion;
  } else {
    m.Allow("kinematic_base");
  }
  if (m.Has("drive")) {
    const StrictMap d = m.Map("drive");
    s.drive.torque_limit = d.Optional<double>("torque_limit", s.drive.torque_limit);
    s.drive.speed_limit = d.Optional<double>("speed_limit", s.drive.speed_limit);
    s.drive.kd_damping = d.Optional<double>("kd_damping", s.drive.kd_damping);
    s.drive.watchdog_timeout_s = d.Optional<double>("watchdog_timeout_s", s.drive.watchdog_timeout_s);
    d.Finish();
  } else {
    m.Allow("drive");
  }
  m.Finish();
  return s;
}

std::vector<Push> ReadPushes(const StrictMap& root, const std::string& file) {
  std::vector<Push> out;
  if (!root.Has("pushes")) {
    root.Allow("pushes");
    return out;
  }
  const YAML::Node list = root.Sequence("pushes");
  for (size_t i = 0; i < list.size(); ++i) {
    const StrictMap m = config::SequenceEntry(list, i, file, "pushes");
    Push p;
    p.start_s = m.Required<double>("start_s");
    p.duration_s = m.Required<double>("duration_s");
    const auto f = m.RequiredVector("force", 3);
    p.force = {f[0], f[1], f[2]};
    m.Finish();
    out.push_back(p);
  }
  return out;
}

Criteria ReadCriteria(const StrictMap& m) {
  Criteria c;
  if (m.Has("base_height")) {
    const StrictMap h = m.Map("base_height");
    c.base_height_target = h.Required<double>("target");
    c.base_height_tolerance = h.Required<double>("tolerance");
    h.Finish();
  } else {
    m.Allow("base_height");
  }
  c.settle_time_s = m.Optional<double>("settle_time_s", c.settle_time_s);
  if (m.Has("max_tilt_deg")) c.max_tilt_deg = m.Required<double>("max_tilt_deg");
  else m.Allow("max_tilt_deg");
  c.min_base_height = m.Optional<double>("min_base_height", c.min_base_height);
  c.no_body_contact = m.Optional<bool>("no_body_contact", c.no_body_contact);
  c.no_safety_trips = m.Optional<bool>("no_safety_trips", c.no_safety_trips);
  if (m.Has("velocity_tracking")) {
    const StrictMap v = m.Map("velocity_tracking");
    Criteria::VelocityTracking t;
    t.max_rms = v.Required<double>("max_rms");
    t.max_yaw_rms = v.Required<double>("max_yaw_rms");
    t.window_s = v.Optional<double>("window_s", t.window_s);
    t.transient_s = v.Optional<double>("transient_s", t.transient_s);
    if (!(t.window_s > 0 && t.transient_s >= 0)) {
      v.Fail("", "'criteria.velocity_tracking': window_s must be positive, transient_s non-negative");
    }
    v.Finish();
    c.velocity_tracking = t;
  } else {
    m.Allow("velocity_tracking");
  }
  if (m.Has("max_stance_slip_m")) c.max_stance_slip_m = m.Required<double>("max_stance_slip_m");
  else m.Allow("max_stance_slip_m");
  if (m.Has("hip_foot_distance_m")) {
    const auto d = m.RequiredVector("hip_foot_distance_m", 2);
    if (!(d[0] < d[1])) m.Fail("hip_foot_distance_m", "'criteria.hip_foot_distance_m' must be [min, max], min < max");
    c.hip_foot_distance_m = std::array<double, 2>{d[0], d[1]};
  } else {
    m.Allow("hip_foot_distance_m");
  }
  m.Finish();
  return c;
}

}  // namespace

Scenario LoadScenario(const std::string& path) {
  const YAML::Node root_node = config::LoadYamlFile(path);
  const StrictMap root(root_node, path, "");
  Scenario s;
  s.file = path;
  s.name = std::filesystem::path(path).stem().string();
  s.description = root.Optional<std::string>("description", "");
  s.seed = root.Required<std::uint32_t>("seed");
  s.duration_s = root.Required<double>("duration_s");
  if (!(s.duration_s > 0 && s.duration_s < 3600)) {
    root.Fail("duration_s", "'duration_s' must be in (0, 3600) s");
  }
  s.scene = scenes::ReadSceneParams(root.Map("scene"), s.seed);
  s.initial = ReadInitial(root.Map("initial"));
  if (root.Has("sim")) s.sim = ReadSim(root.Map("sim"));
  else root.Allow("sim");
  s.controller_config =
      root.Optional<std::string>("controller_config", "config/controller/default.yaml");
  s.commands = command::ReadCommandTimeline(root);
  s.pushes = ReadPushes(root, path);
  if (root.Has("faults")) {
    const StrictMap f = root.Map("faults");
    if (f.Has("kill_controller_at_s")) s.faults.kill_controller_at_s = f.Required<double>("kill_controller_at_s");
    else f.Allow("kill_controller_at_s");
    if (f.Has("kill_sim_at_s")) s.faults.kill_sim_at_s = f.Required<double>("kill_sim_at_s");
    else f.Allow("kill_sim_at_s");
    f.Finish();
  } else {
    root.Allow("faults");
  }
  s.criteria = ReadCriteria(root.Map("criteria"));
  if (root.Has("video")) {
    const StrictMap v = root.Map("video");
    s.video.width = v.Optional<int>("width", s.video.width);
    s.video.height = v.Optional<int>("height", s.video.height);
    s.video.fps = v.Optional<double>("fps", s.video.fps);
    v.Finish();
  } else {
    root.Allow("video");
  }
  if (root.Has("depth_camera")) {
    const StrictMap d = root.Map("depth_camera");
    DepthCameraOptions c;
    const auto model = d.Required<std::string>("model");
    bool known = false;
    for (const auto m : {hal::DepthModel::kIdeal, hal::DepthModel::kStereoNoise, hal::DepthModel::kSgbm}) {
      if (model == hal::ToString(m)) {
        c.model = m;
        known = true;
      }
    }
    if (!known) d.Fail("model", "'depth_camera.model' must be ideal, stereo_noise or sgbm, not '" + model + "'");
    c.width = d.Optional<int>("width", c.width);
    c.height = d.Optional<int>("height", c.height);
    if (c.width < 16 || c.height < 16 || c.width > 848 || c.height > 480) {
      d.Fail("", "'depth_camera': width x height must be within 16x16 .. 848x480");
    }
    c.rate_hz = d.Optional<double>("rate_hz", c.rate_hz);
    c.fovy_deg = d.Optional<double>("fovy_deg", c.fovy_deg);
    c.sigma_disparity_px = d.Optional<double>("sigma_disparity_px", c.sigma_disparity_px);
    c.random_dropout_probability =
        d.Optional<double>("random_dropout_probability", c.random_dropout_probability);
    if (!(c.rate_hz > 0 && c.rate_hz <= 100) || !(c.fovy_deg > 10 && c.fovy_deg < 120)) {
      d.Fail("", "'depth_camera': rate_hz must be in (0, 100] and fovy_deg in (10, 120)");
    }
    d.Finish();
    s.depth_camera = c;
  } else {
    root.Allow("depth_camera");
  }
  root.Finish();
  return s;
}

}  // namespace stride::scenario
