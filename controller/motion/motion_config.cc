#include "motion/motion_config.h"

#include <stdexcept>

#include "config/strict_yaml.h"
#include "gait/gait_pattern.h"

namespace stride::motion {
namespace {

Vector6d Read6(const config::StrictMap& m, const std::string& key) {
  return Vector6d(m.RequiredArray<6>(key).data());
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

namespace {

void Fail(const std::string& m) { throw std::invalid_argument("motion config: " + m); }

// one validator per YAML section, so that a loader error names the section's line
void ValidateModel(const MotionConfig& c) {
  if (!(c.mass > 0) || !(c.gravity > 0)) Fail("mass and gravity must be > 0");
  if (!(c.d_min >= 0) || !(c.d_max > c.d_min)) Fail("need 0 <= d_min < d_max");
}

void ValidateDiscretization(const MotionConfig& c) {
  if (!(c.max_spline_duration > 0)) Fail("max_spline_duration must be > 0");
  if (c.objective_samples < 1 || c.path_deviation_samples < 1 || c.zmp_samples < 1 ||
      c.kinematic_samples < 1) {
    Fail("sample counts must be >= 1");
  }
}

void ValidateProblem(const MotionConfig& c) {
  for (int i = 0; i < kNumDofs; ++i) {
    if (!(c.kinematic_weights[i] >= 0 && c.kinematic_weights[i] <= 1)) {
      Fail("kinematic_weights must be in [0, 1]");
    }
  }
}

void ValidateWeights(const MotionConfig& c) {
  for (int i = 0; i < kNumDofs; ++i) {
    if (c.w_acceleration[i] < 0 || c.w_previous_pos[i] < 0 || c.w_previous_vel[i] < 0 ||
        c.w_initial_pos[i] < 0 || c.w_initial_vel[i] < 0 || c.w_final_pos[i] < 0 ||
        c.w_final_vel[i] < 0 || c.w_path_pos[i] < 0 || c.w_path_vel[i] < 0) {
      Fail("objective weights must be >= 0");
    }
    if (!(c.final_box[i] > 0)) Fail("final_box entries must be > 0");
  }
}

void ValidateSlacks(const MotionConfig& c) {
  if (c.soft_zmp_rows < 0 || c.soft_kinematic_rows < 0) Fail("soft row counts must be >= 0");
  if (!(c.path_slack.lambda_quad > 0) || !(c.soft_slack.lambda_quad > 0) ||
      c.path_slack.lambda_lin < 0 || c.soft_slack.lambda_lin < 0) {
    Fail("slack penalties: lambda_quad > 0, lambda_lin >= 0");
  }
}

void ValidateSqp(const MotionConfig& c) {
  if (c.sqp.max_iterations < 1 || !(c.sqp.max_time > 0)) Fail("sqp limits must be > 0");
  if (!(c.sqp.backtrack > 0 && c.sqp.backtrack < 1)) Fail("sqp.backtrack must be in (0, 1)");
}

}  // namespace

void Validate(const MotionConfig& c) {
  ValidateModel(c);
  ValidateDiscretization(c);
  ValidateProblem(c);
  ValidateWeights(c);
  ValidateSlacks(c);
  ValidateSqp(c);
}

MotionConfig LoadMotionConfig(const std::string& path) {
  const config::StrictMap root(config::LoadYamlFile(path), path, "");
  MotionConfig c;
  {
    const config::StrictMap m = root.Map("model");
    c.mass = m.Required<double>("mass");
    c.gravity = m.Required<double>("gravity");
    c.inertia = Eigen::Vector3d(m.RequiredArray<3>("inertia").data());
    c.d_min = m.Required<double>("d_min");
    c.d_max = m.Required<double>("d_max");
    const config::StrictMap hips = m.Map("p_com_hip");
    for (int i = 0; i < gait::kNumLegs; ++i) {
      c.p_com_hip[i] = Eigen::Vector3d(hips.RequiredArray<3>(gait::kLegNames[i]).data());
    }
    hips.Finish();
    m.Finish();
    m.CheckValid([&] { ValidateModel(c); });
  }
  {
    const config::StrictMap m = root.Map("discretization");
    c.max_spline_duration = m.Required<double>("max_spline_duration");
    c.objective_samples = m.Required<int>("objective_samples");
    c.path_deviation_samples = m.Required<int>("path_deviation_samples");
    c.zmp_samples = m.Required<int>("zmp_samples");
    c.kinematic_samples = m.Required<int>("kinematic_samples");
    m.Finish();
    m.CheckValid([&] { ValidateDiscretization(c); });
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
    m.CheckValid([&] { ValidateProblem(c); });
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
    m.CheckValid([&] { ValidateWeights(c); });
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
    m.CheckValid([&] { ValidateSlacks(c); });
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
    m.CheckValid([&] { ValidateSqp(c); });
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
  root.CheckValid([&] { Validate(c); });  // (every section is checked above already)
  return c;
}

}  // namespace stride::motion
