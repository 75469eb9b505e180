#include "scenarios/parser/scenario.h"

#include <filesystem>

#include "config/strict_yaml.h"
#include "scenarios/parser/perturbation_options_reader.h"
#include "scenarios/parser/sensor_options_reader.h"

namespace stride::scenario {
namespace {

using config::StrictMap;

InitialPose ReadInitial(const StrictMap& m) {
  InitialPose p;
  p.keyframe = m.Required<std::string>("keyframe");
  if (m.Has("position")) {
    const auto xy = m.RequiredVector("position", 2, config::Closed(-100, 100));
    p.position = {xy[0], xy[1]};
  } else {
    m.Allow("position");
  }
  p.yaw_deg = m.OptionalNumber("yaw_deg", 0.0, config::Closed(-360, 360));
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
  s.control_period_s = m.OptionalNumber("control_period_s", s.control_period_s, config::OpenClosed(0, 0.1));
  s.physics_substeps = m.OptionalInt("physics_substeps", s.physics_substeps, 1, 100);
  s.controller_timeout_s = m.OptionalNumber("controller_timeout_s", s.controller_timeout_s, config::OpenClosed(0, 600));
  s.startup_timeout_s = m.OptionalNumber("startup_timeout_s", s.startup_timeout_s, config::OpenClosed(0, 3600));
  s.after_controller_loss_s =
      m.OptionalNumber("after_controller_loss_s", s.after_controller_loss_s, config::Closed(0, 60));
  if (m.Has("kinematic_base")) {
    const StrictMap k = m.Map("kinematic_base");
    KinematicBaseMotion motion;
    motion.start_s = k.RequiredNumber("start_s", config::NonNegative());
    motion.duration_s = k.RequiredNumber("duration_s", config::NonNegative());
    const auto v = k.RequiredVector("velocity", 2, config::Closed(-10, 10));
    motion.velocity = {v[0], v[1]};
    k.Finish();
    s.kinematic_base = motion;
  } else {
    m.Allow("kinematic_base");
  }
  if (m.Has("drive")) {
    const StrictMap d = m.Map("drive");
    s.drive.torque_limit = d.OptionalNumber("torque_limit", s.drive.torque_limit, config::OpenClosed(0, 1000));
    s.drive.speed_limit = d.OptionalNumber("speed_limit", s.drive.speed_limit, config::OpenClosed(0, 100));
    s.drive.kd_damping = d.OptionalNumber("kd_damping", s.drive.kd_damping, config::OpenClosed(0, 100));
    s.drive.watchdog_timeout_s =
        d.OptionalNumber("watchdog_timeout_s", s.drive.watchdog_timeout_s, config::OpenClosed(0, 10));
    d.Finish();
  } else {
    m.Allow("drive");
  }
  if (m.Has("sensors"))
    s.sensors = ReadSensorOptions(m.Map("sensors"));
  else
    m.Allow("sensors");
  if (m.Has("perturbations"))
    s.perturbations = ReadPerturbationOptions(m.Map("perturbations"));
  else
    m.Allow("perturbations");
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
    p.start_s = m.RequiredNumber("start_s", config::NonNegative());
    p.duration_s = m.RequiredNumber("duration_s", config::Positive());
    const auto f = m.RequiredVector("force", 3, config::Closed(-10000, 10000));
    p.force = {f[0], f[1], f[2]};
    m.Finish();
    out.push_back(p);
  }
  return out;
}

Criteria::Reach ReadReach(const StrictMap& m, double duration_s) {
  Criteria::Reach r;
  auto bound = [&m](const char* key) -> std::optional<double> {
    if (!m.Has(key)) {
      m.Allow(key);
      return std::nullopt;
    }
    return m.RequiredNumber(key, config::Closed(-100, 100));
  };
  r.x_min = bound("x_min");
  r.x_max = bound("x_max");
  r.y_min = bound("y_min");
  r.y_max = bound("y_max");
  r.by_s = m.RequiredNumber("by_s", config::OpenClosed(0, duration_s));
  if (!r.x_min && !r.x_max && !r.y_min && !r.y_max) {
    m.Fail("", "'" + m.path() + "' needs at least one of x_min, x_max, y_min, y_max");
  }
  if (r.x_min && r.x_max && !(*r.x_min < *r.x_max)) {
    m.Fail("x_max", "'" + m.KeyPath("x_max") + "' must be greater than x_min");
  }
  if (r.y_min && r.y_max && !(*r.y_min < *r.y_max)) {
    m.Fail("y_max", "'" + m.KeyPath("y_max") + "' must be greater than y_min");
  }
  m.Finish();
  return r;
}

Criteria::Estimator ReadEstimatorCriteria(const StrictMap& m) {
  Criteria::Estimator e;
  const auto bound = [&m](const char* key, const config::Range& range, std::optional<double>& out) {
    if (m.Has(key))
      out = m.RequiredNumber(key, range);
    else
      m.Allow(key);
  };
  bound("velocity_rms_max", config::OpenClosed(0, 10), e.velocity_rms_max);
  bound("roll_pitch_rms_max_deg", config::OpenClosed(0, 90), e.roll_pitch_rms_max_deg);
  bound("drift_max_fraction", config::OpenClosed(0, 10), e.drift_max_fraction);
  bound("vertical_drift_max_fraction", config::OpenClosed(0, 10), e.vertical_drift_max_fraction);
  bound("yaw_drift_max_deg_per_m", config::OpenClosed(0, 360), e.yaw_drift_max_deg_per_m);
  if (!e.velocity_rms_max && !e.roll_pitch_rms_max_deg && !e.drift_max_fraction && !e.vertical_drift_max_fraction &&
      !e.yaw_drift_max_deg_per_m) {
    m.Fail("", "'" + m.path() +
                   "' needs at least one of velocity_rms_max, roll_pitch_rms_max_deg, "
                   "drift_max_fraction, vertical_drift_max_fraction, yaw_drift_max_deg_per_m");
  }
  m.Finish();
  return e;
}

Criteria ReadCriteria(const StrictMap& m, double duration_s) {
  Criteria c;
  if (m.Has("base_height")) {
    const StrictMap h = m.Map("base_height");
    c.base_height_target = h.RequiredNumber("target", config::OpenClosed(0, 2));
    c.base_height_tolerance = h.RequiredNumber("tolerance", config::Positive());
    h.Finish();
  } else {
    m.Allow("base_height");
  }
  c.settle_time_s = m.OptionalNumber("settle_time_s", c.settle_time_s, config::NonNegative());
  if (m.Has("max_tilt_deg"))
    c.max_tilt_deg = m.RequiredNumber("max_tilt_deg", config::OpenClosed(0, 90));
  else
    m.Allow("max_tilt_deg");
  c.min_base_height = m.OptionalNumber("min_base_height", c.min_base_height, config::Closed(0, 2));
  c.no_body_contact = m.Optional<bool>("no_body_contact", c.no_body_contact);
  c.no_safety_trips = m.Optional<bool>("no_safety_trips", c.no_safety_trips);
  if (m.Has("velocity_tracking")) {
    const StrictMap v = m.Map("velocity_tracking");
    Criteria::VelocityTracking t;
    t.max_rms = v.RequiredNumber("max_rms", config::Positive());
    t.max_yaw_rms = v.RequiredNumber("max_yaw_rms", config::Positive());
    t.window_s = v.OptionalNumber("window_s", t.window_s, config::OpenClosed(0, 60));
    t.transient_s = v.OptionalNumber("transient_s", t.transient_s, config::Closed(0, 60));
    v.Finish();
    c.velocity_tracking = t;
  } else {
    m.Allow("velocity_tracking");
  }
  if (m.Has("max_stance_slip_m"))
    c.max_stance_slip_m = m.RequiredNumber("max_stance_slip_m", config::Positive());
  else
    m.Allow("max_stance_slip_m");
  if (m.Has("hip_foot_distance_m")) {
    const auto d = m.RequiredVector("hip_foot_distance_m", 2, config::Closed(0, 2));
    if (!(d[0] < d[1])) m.Fail("hip_foot_distance_m", "'criteria.hip_foot_distance_m' must be [min, max], min < max");
    c.hip_foot_distance_m = std::array<double, 2>{d[0], d[1]};
  } else {
    m.Allow("hip_foot_distance_m");
  }
  if (m.Has("reach"))
    c.reach = ReadReach(m.Map("reach"), duration_s);
  else
    m.Allow("reach");
  if (m.Has("estimator"))
    c.estimator = ReadEstimatorCriteria(m.Map("estimator"));
  else
    m.Allow("estimator");
  m.Finish();
  return c;
}

}  // namespace

const char* ToString(VideoView view) {
  switch (view) {
    case VideoView::kFollow: return "follow";
    case VideoView::kSide: return "side";
    case VideoView::kTop: return "top";
  }
  return "unknown";
}

std::string SimRobotModel(const Scenario& scenario) {
  const std::string& model = scenario.sim.perturbations.robot_model;
  return model.empty() ? kDefaultRobotModel : model;
}

Scenario LoadScenario(const std::string& path) {
  const YAML::Node root_node = config::LoadYamlFile(path);
  const StrictMap root(root_node, path, "");
  Scenario s;
  s.file = path;
  s.name = std::filesystem::path(path).stem().string();
  s.description = root.Optional<std::string>("description", "");
  s.seed = root.Required<std::uint32_t>("seed");
  s.duration_s = root.RequiredNumber("duration_s", config::Open(0, 3600));
  s.scene = scenes::ReadSceneParams(root.Map("scene"), s.seed);
  s.initial = ReadInitial(root.Map("initial"));
  if (root.Has("sim"))
    s.sim = ReadSim(root.Map("sim"));
  else
    root.Allow("sim");
  s.controller_config = root.Optional<std::string>("controller_config", "config/controller/default.yaml");
  s.commands = command::ReadCommandTimeline(root);
  s.pushes = ReadPushes(root, path);
  if (root.Has("faults")) {
    const StrictMap f = root.Map("faults");
    if (f.Has("kill_controller_at_s")) {
      s.faults.kill_controller_at_s = f.RequiredNumber("kill_controller_at_s", config::Closed(0, s.duration_s));
    } else
      f.Allow("kill_controller_at_s");
    if (f.Has("kill_sim_at_s"))
      s.faults.kill_sim_at_s = f.RequiredNumber("kill_sim_at_s", config::Closed(0, s.duration_s));
    else
      f.Allow("kill_sim_at_s");
    f.Finish();
  } else {
    root.Allow("faults");
  }
  s.criteria = ReadCriteria(root.Map("criteria"), s.duration_s);
  if (root.Has("video")) {
    const StrictMap v = root.Map("video");
    // the video is rendered into the scene's offscreen buffer; the encoder needs even sizes
    s.video.width = v.OptionalInt("width", s.video.width, 16, s.scene.offscreen_width);
    s.video.height = v.OptionalInt("height", s.video.height, 16, s.scene.offscreen_height);
    if (s.video.width % 2 != 0 || s.video.height % 2 != 0) {
      v.Fail("", "'video': width and height must be even (" + std::to_string(s.video.width) + "x" +
                     std::to_string(s.video.height) + ")");
    }
    s.video.fps = v.OptionalNumber("fps", s.video.fps, config::OpenClosed(0, 240));
    const std::string view = v.Optional<std::string>("view", ToString(s.video.view));
    bool known_view = false;
    for (const auto candidate : {VideoView::kFollow, VideoView::kSide, VideoView::kTop}) {
      if (view == ToString(candidate)) {
        s.video.view = candidate;
        known_view = true;
      }
    }
    if (!known_view) v.Fail("view", "'video.view' must be follow, side or top, not '" + view + "'");
    if (v.Has("distance_m")) {
      s.video.distance_m = v.RequiredNumber("distance_m", config::OpenClosed(0.5, 20));
    } else {
      v.Allow("distance_m");
    }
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
    c.width = d.OptionalInt("width", c.width, 16, 848);
    c.height = d.OptionalInt("height", c.height, 16, 480);
    c.rate_hz = d.OptionalNumber("rate_hz", c.rate_hz, config::OpenClosed(0, 100));
    c.fovy_deg = d.OptionalNumber("fovy_deg", c.fovy_deg, config::Open(10, 120));
    c.sigma_disparity_px = d.OptionalNumber("sigma_disparity_px", c.sigma_disparity_px, config::Closed(0, 10));
    c.random_dropout_probability =
        d.OptionalNumber("random_dropout_probability", c.random_dropout_probability, config::ClosedOpen(0, 1));
    // one frame in flight at a time: delivered before the next exposure
    c.latency_s = d.OptionalNumber("latency_s", c.latency_s, config::ClosedOpen(0, 1.0 / c.rate_hz));
    d.Finish();
    s.depth_camera = c;
  } else {
    root.Allow("depth_camera");
  }
  root.Finish();
  return s;
}

}  // namespace stride::scenario
