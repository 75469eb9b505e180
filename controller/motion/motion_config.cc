#include "motion/motion_config.h"

#include <stdexcept>

#include "config/strict_yaml.h"
#include "gait/gait_pattern.h"

namespace stride::motion {
namespace {

Vector6d Read6(const config::StrictMap& m, const std::string& key) {
  const std::vector<double> v = m.RequiredVector(key, 6);
  return Eigen::Map<const Vector6d>(v.data());
}

Eigen::Vector3d Read3(const config::StrictMap& m, const std::string& key) {
  const std::vector<double> v = m.RequiredVector(key, 3);
  return Eigen::Vector3d(v[0], v[1], v[2]);
}

SlackPenalty ReadSlack(const config::StrictMap& m) {
  SlackPenalty s;
  s.lambda_lin = m.Required<double>("lambda_lin");
  s.lambda_quad = m.Required<double>("lambda_quad");
  m.Finish();
  return s;
}

}  // namespace

int NumActiveDofs(DofSet set) {
  switch (set) {
    case DofSet::kXy:
      return 2;
    case DofSet::kXyz:
      return 3;
    case DofSet::kAll:
      return 6;
  }
  return 6;
}

const char* ToString(DofSet set) {
  switch (set) {
    case DofSet::kXy:
      return "xy";
    case DofSet::kXyz:
      return "xyz";
    case DofSet::kAll:
      return "all";
  }
  return "?";
}

DofSet DofSetFromString(const std::string& s) {
  if (s == "xy") return DofSet::kXy;
  if (s == "xyz") return DofSet::kXyz;
  if (s == "all") return DofSet::kAll;
  throw std::invalid_argument("dof set must be one of xy, xyz, all (got '" + s + "')");
}

void Validate(const MotionConfig& c) {
  auto fail = [](const std::string& m) { throw std::invalid_argument("motion config: " + m); };
  if (!(c.mass > 0) || !(c.gravity > 0)) fail("mass and gravity must be > 0");
  if (!(c.d_min >= 0) || !(c.d_max > c.d_min)) fail("need 0 <= d_min < d_max");
  if (!(c.max_spline_duration > 0)) fail("max_spline_duration must be > 0");
  if (c.objective_samples < 1 || c.path_deviation_samples < 1 || c.zmp_samples < 1 ||
      c.kinematic_samples < 1) {
    fail("sample counts must be >= 1");
  }
  for (int i = 0; i < kNumDofs; ++i) {
    if (!(c.kinematic_weights[i] >= 0 && c.kinematic_weights[i] <= 1)) {
      fail("kinematic_weights must be in [0, 1]");
    }
    if (c.w_acceleration[i] < 0 || c.w_previous_pos[i] < 0 || c.w_previous_vel[i] < 0 ||
        c.w_initial_pos[i] < 0 || c.w_initial_vel[i] < 0 || c.w_final_pos[i] < 0 ||
        c.w_final_vel[i] < 0 || c.w_path_pos[i] < 0 || c.w_path_vel[i] < 0) {
      fail("objective weights must be >= 0");
    }
    if (!(c.final_box[i] > 0)) fail("final_box entries must be > 0");
  }
  if (c.soft_zmp_rows < 0 || c.soft_kinematic_rows < 0) fail("soft row counts must be >= 0");
  if (!(c.path_slack.lambda_quad > 0) || !(c.soft_slack.lambda_quad > 0) ||
      c.path_slack.lambda_lin < 0 || c.soft_slack.lambda_lin < 0) {
    fail("slack penalties: lambda_quad > 0, lambda_lin >= 0");
  }
  if (c.sqp.max_iterations < 1 || !(c.sqp.max_time > 0)) fail("sqp limits must be > 0");
  if (!(c.sqp.backtrack > 0 && c.sqp.backtrack < 1)) fail("sqp.backtrack must be in (0, 1)");
}

MotionConfig LoadMotionConfig(const std::string& path) {
  const config::StrictMap root(config::LoadYamlFile(path), path, "");
  MotionConfig c;
  {
    const config::StrictMap m = root.Map("model");
    c.mass = m.Required<double>("mass");
    c.gravity = m.Required<double>("gravity");
    c.inertia = Read3(m, "inertia");
    c.d_min = m.Required<double>("d_min");
    c.d_max = m.Required<double>("d_max");
    const config::StrictMap hips = m.Map("p_com_hip");
    for (int i = 0; i < gait::kNumLegs; ++i) c.p_com_hip[i] = Read3(hips, gait::kLegNames[i]);
    hips.Finish();
    m.Finish();
  }
  {
    const config::StrictMap m = root.Map("discretization");
    c.max_spline_duration = m.Required<double>("max_spline_duration");
    c.objective_samples = m.Required<int>("objective_samples");
    c.path_deviation_samples = m.Required<int>("path_deviation_samples");
    c.zmp_samples = m.Required<int>("zmp_samples");
    c.kinematic_samples = m.Required<int>("kinematic_samples");
    m.Finish();
  }
  {
    const config::StrictMap m = root.Map("problem");
    try {
      c.dofs = DofSetFromString(m.Required<std::string>("dofs"));
    } catch (const std::invalid_argument& e) {
      m.Fail("dofs", e.what());
    }
    c.kinematic_constraints = m.Required<bool>("kinematic_constraints");
    c.kinematic_weights = Read6(m, "kinematic_weights");
    m.Finish();
  }
  {
    const config::StrictMap m = root.Map("weights");
    c.w_acceleration = Read6(m, "acceleration");
    c.w_previous_pos = Read6(m, "previous_position");
    c.w_previous_vel = Read6(m, "previous_velocity");
    c.w_initial_pos = Read6(m, "initial_position");
    c.w_initial_vel = Read6(m, "initial_velocity");
    c.w_final_pos = Read6(m, "final_position");
    c.w_final_vel = Read6(m, "final_velocity");
    c.w_path_pos = Read6(m, "path_position");
    c.w_path_vel = Read6(m, "path_velocity");
    c.final_box = Read6(m, "final_box");
    m.Finish();
  }
  {
    const config::StrictMap m = root.Map("zmp");
    c.zmp_margin = m.Required<double>("margin");
    c.line_half_width = m.Required<double>("line_half_width");
    c.point_half_width = m.Required<double>("point_half_width");
    m.Finish();
  }
  {
    const config::StrictMap m = root.Map("slacks");
    c.path_deviation_slacks = m.Required<bool>("path_deviation");
    c.path_slack = ReadSlack(m.Map("path_penalty"));
    c.soft_zmp_rows = m.Required<int>("soft_zmp_rows");
    c.soft_kinematic_rows = m.Required<int>("soft_kinematic_rows");
    c.soft_slack = ReadSlack(m.Map("soft_penalty"));
    m.Finish();
  }
  {
    const std::string backend = root.Required<std::string>("backend");
    if (backend == "sqp") {
      c.backend = Backend::kSqp;
    } else if (backend == "ipopt") {
      c.backend = Backend::kIpopt;
    } else {
      root.Fail("backend", "backend must be 'sqp' or 'ipopt' (got '" + backend + "')");
    }
  }
  {
    const config::StrictMap m = root.Map("sqp");
    c.sqp.max_iterations = m.Required<int>("max_iterations");
    c.sqp.max_time = m.Required<double>("max_time");
    c.sqp.step_tolerance = m.Required<double>("step_tolerance");
    c.sqp.kkt_tolerance = m.Required<double>("kkt_tolerance");
    c.sqp.constraint_tolerance = m.Required<double>("constraint_tolerance");
    c.sqp.armijo = m.Required<double>("armijo");
    c.sqp.backtrack = m.Required<double>("backtrack");
    c.sqp.min_step = m.Required<double>("min_step");
    c.sqp.penalty_factor = m.Required<double>("penalty_factor");
    c.sqp.constraint_hessian = m.Required<bool>("constraint_hessian");
    c.sqp.hessian_regularization = m.Required<double>("hessian_regularization");
    m.Finish();
  }
  {
    const config::StrictMap m = root.Map("ipopt");
    c.ipopt.tolerance = m.Required<double>("tolerance");
    c.ipopt.constraint_tolerance = m.Required<double>("constraint_tolerance");
    c.ipopt.max_iterations = m.Required<int>("max_iterations");
    c.ipopt.max_cpu_time = m.Required<double>("max_cpu_time");
    c.ipopt.limited_memory_hessian = m.Required<bool>("limited_memory_hessian");
    c.ipopt.print_level = m.Required<int>("print_level");
    m.Finish();
  }
  root.Finish();
  try {
    Validate(c);
  } catch (const std::invalid_argument& e) {
    throw config::ConfigError(path + ": " + e.what());
  }
  return c;
}

}  // namespace stride::motion
