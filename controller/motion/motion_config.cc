#include "motion/motion_config.h"

#include <stdexcept>

#include "config/strict_yaml.h"
#include "gait/gait_pattern.h"

namespace stride::motion {
namespace {

using config::Closed;
using config::NonNegative;
using config::Open;
using config::OpenClosed;
using config::Positive;

SlackPenalty ReadSlack(const config::StrictMap& m) {
  SlackPenalty s;
  s.lambda_lin = m.RequiredNumber("lambda_lin", NonNegative());
  s.lambda_quad = m.RequiredNumber("lambda_quad", Positive());
  m.Finish();
  return s;
}

}  // namespace

int NumActiveDofs(DofSet set) {
  switch (set) {
    case DofSet::kXy: return 2;
    case DofSet::kXyz: return 3;
    case DofSet::kAll: return 6;
  }
  return 6;
}

const char* ToString(DofSet set) {
  switch (set) {
    case DofSet::kXy: return "xy";
    case DofSet::kXyz: return "xyz";
    case DofSet::kAll: return "all";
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
  if (c.objective_samples < 1 || c.path_deviation_samples < 1 || c.zmp_samples < 1 || c.kinematic_samples < 1) {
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
    if (c.w_acceleration[i] < 0 || c.w_previous_pos[i] < 0 || c.w_previous_vel[i] < 0 || c.w_initial_pos[i] < 0 ||
        c.w_initial_vel[i] < 0 || c.w_final_pos[i] < 0 || c.w_final_vel[i] < 0 || c.w_path_pos[i] < 0 ||
        c.w_path_vel[i] < 0) {
      Fail("objective weights must be >= 0");
    }
    if (!(c.final_box[i] > 0)) Fail("final_box entries must be > 0");
  }
}

void ValidateSlacks(const MotionConfig& c) {
  if (c.soft_zmp_rows < 0 || c.soft_kinematic_rows < 0) Fail("soft row counts must be >= 0");
  if (!(c.path_penalty.lambda_quad > 0) || !(c.soft_penalty.lambda_quad > 0) || c.path_penalty.lambda_lin < 0 ||
      c.soft_penalty.lambda_lin < 0) {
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
    c.mass = m.RequiredNumber("mass", Positive());
    c.gravity = m.RequiredNumber("gravity", Positive());
    c.inertia = m.RequiredEigen<3>("inertia", Positive());
    c.d_min = m.RequiredNumber("d_min", NonNegative());
    c.d_max = m.RequiredNumber("d_max", Positive());
    const config::StrictMap hips = m.Map("p_com_hip");
    for (int i = 0; i < gait::kNumLegs; ++i) {
      c.p_com_hip[i] = hips.RequiredEigen<3>(gait::kLegNames[i], Closed(-1, 1));
    }
    hips.Finish();
    m.Finish();
    m.CheckValid([&] { ValidateModel(c); });
  }
  {
    const config::StrictMap m = root.Map("discretization");
    c.max_spline_duration = m.RequiredNumber("max_spline_duration", OpenClosed(0, 10));
    c.objective_samples = m.RequiredInt("objective_samples", 1, 100);
    c.path_deviation_samples = m.RequiredInt("path_deviation_samples", 1, 100);
    c.zmp_samples = m.RequiredInt("zmp_samples", 1, 100);
    c.kinematic_samples = m.RequiredInt("kinematic_samples", 1, 100);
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
    c.kinematic_weights = m.RequiredEigen<6>("kinematic_weights", Closed(0, 1));
    m.Finish();
    m.CheckValid([&] { ValidateProblem(c); });
  }
  {
    const config::StrictMap m = root.Map("weights");
    c.w_acceleration = m.RequiredEigen<6>("acceleration", NonNegative());
    c.w_previous_pos = m.RequiredEigen<6>("previous_position", NonNegative());
    c.w_previous_vel = m.RequiredEigen<6>("previous_velocity", NonNegative());
    c.w_initial_pos = m.RequiredEigen<6>("initial_position", NonNegative());
    c.w_initial_vel = m.RequiredEigen<6>("initial_velocity", NonNegative());
    c.w_final_pos = m.RequiredEigen<6>("final_position", NonNegative());
    c.w_final_vel = m.RequiredEigen<6>("final_velocity", NonNegative());
    c.w_path_pos = m.RequiredEigen<6>("path_position", NonNegative());
    c.w_path_vel = m.RequiredEigen<6>("path_velocity", NonNegative());
    c.final_box = m.RequiredEigen<6>("final_box", Positive());
    m.Finish();
    m.CheckValid([&] { ValidateWeights(c); });
  }
  {
    const config::StrictMap m = root.Map("zmp");
    c.zmp_margin = m.RequiredNumber("margin", Closed(0, 0.2));
    c.line_half_width = m.RequiredNumber("line_half_width", OpenClosed(0, 0.2));
    c.point_half_width = m.RequiredNumber("point_half_width", OpenClosed(0, 0.2));
    m.Finish();
  }
  {
    const config::StrictMap m = root.Map("slacks");
    c.path_deviation_slacks = m.Required<bool>("path_deviation");
    c.path_penalty = ReadSlack(m.Map("path_penalty"));
    c.soft_zmp_rows = m.RequiredInt("soft_zmp_rows", 0, 1000);
    c.soft_kinematic_rows = m.RequiredInt("soft_kinematic_rows", 0, 1000);
    c.soft_penalty = ReadSlack(m.Map("soft_penalty"));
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
    c.sqp.max_iterations = m.RequiredInt("max_iterations", 1, 1000);
    c.sqp.max_time = m.RequiredNumber("max_time", Positive());
    c.sqp.step_tolerance = m.RequiredNumber("step_tolerance", Positive());
    c.sqp.kkt_tolerance = m.RequiredNumber("kkt_tolerance", Positive());
    c.sqp.constraint_tolerance = m.RequiredNumber("constraint_tolerance", Positive());
    c.sqp.armijo = m.RequiredNumber("armijo", Open(0, 1));
    c.sqp.backtrack = m.RequiredNumber("backtrack", Open(0, 1));
    c.sqp.min_step = m.RequiredNumber("min_step", Open(0, 1));
    c.sqp.penalty_factor = m.RequiredNumber("penalty_factor", config::Range{1.0, config::Positive().hi, false, true});
    c.sqp.constraint_hessian = m.Required<bool>("constraint_hessian");
    c.sqp.hessian_regularization = m.RequiredNumber("hessian_regularization", NonNegative());
    m.Finish();
    m.CheckValid([&] { ValidateSqp(c); });
  }
  {
    const config::StrictMap m = root.Map("ipopt");
    c.ipopt.tolerance = m.RequiredNumber("tolerance", Positive());
    c.ipopt.constraint_tolerance = m.RequiredNumber("constraint_tolerance", Positive());
    c.ipopt.max_iterations = m.RequiredInt("max_iterations", 1, 1000000);
    c.ipopt.max_cpu_time = m.RequiredNumber("max_cpu_time", Positive());
    c.ipopt.limited_memory_hessian = m.Required<bool>("limited_memory_hessian");
    c.ipopt.print_level = m.RequiredInt("print_level", 0, 12);
    m.Finish();
  }
  root.Finish();
  root.CheckValid([&] { Validate(c); });  // (every section is checked above already)
  return c;
}

}  // namespace stride::motion
