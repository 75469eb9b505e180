#include "wbc/wbc_config.h"

#include <stdexcept>

#include "config/strict_yaml.h"

namespace stride::wbc {
namespace {

WbcConfig FromNode(const YAML::Node& root, const std::string& file) {
  const config::StrictMap top(root, file, "");
  const config::StrictMap w = top.Map("wbc");
  top.Finish();
  WbcConfig c;
  c.torque_limit = w.RequiredNumber("torque_limit", config::Positive());
  c.min_normal_force = w.RequiredNumber("min_normal_force", config::NonNegative());
  c.max_normal_force = w.RequiredNumber("max_normal_force", config::Positive());
  c.inscribed_pyramid = w.Required<bool>("inscribed_pyramid");
  c.kp_com = w.RequiredEigen<3>("kp_com", config::NonNegative());
  c.kd_com = w.RequiredEigen<3>("kd_com", config::NonNegative());
  c.kp_base_orientation = w.RequiredEigen<3>("kp_base_orientation", config::NonNegative());
  c.kd_base_orientation = w.RequiredEigen<3>("kd_base_orientation", config::NonNegative());
  c.kp_swing = w.RequiredEigen<3>("kp_swing", config::NonNegative());
  c.kd_swing = w.RequiredEigen<3>("kd_swing", config::NonNegative());
  c.weight_com_linear = w.RequiredNumber("weight_com_linear", config::Positive());
  c.weight_base_angular = w.RequiredNumber("weight_base_angular", config::Positive());
  c.weight_swing = w.RequiredNumber("weight_swing", config::Positive());
  c.regularization = w.RequiredNumber("regularization", config::Positive());
  c.relative_regularization = w.RequiredNumber("relative_regularization", config::NonNegative());
  c.rank_tolerance = w.RequiredNumber("rank_tolerance", config::Open(0, 1));
  c.jdot_time_step = w.RequiredNumber("jdot_time_step", config::Open(0, 1e-2));
  c.compensate_joint_damping = w.Required<bool>("compensate_joint_damping");
  w.Finish();
  w.CheckValid([&] { Validate(c); });
  return c;
}

}  // namespace

void Validate(const WbcConfig& c) {
  auto fail = [](const std::string& m) { throw std::invalid_argument("wbc config: " + m); };
  if (!(c.torque_limit > 0)) fail("torque_limit must be > 0");
  if (!(c.min_normal_force >= 0)) fail("min_normal_force must be >= 0");
  if (!(c.max_normal_force > c.min_normal_force)) fail("max_normal_force must be > min_normal_force");
  for (const Eigen::Vector3d* g :
       {&c.kp_com, &c.kd_com, &c.kp_base_orientation, &c.kd_base_orientation, &c.kp_swing, &c.kd_swing}) {
    if (!(g->array() >= 0).all() || !g->allFinite()) fail("gains must be finite and >= 0");
  }
  if (!(c.weight_com_linear > 0) || !(c.weight_base_angular > 0) || !(c.weight_swing > 0)) {
    fail("task weights must be > 0");
  }
  if (!(c.regularization > 0) || !(c.relative_regularization >= 0)) {
    fail("regularization must be > 0 (relative_regularization >= 0)");
  }
  if (!(c.rank_tolerance > 0 && c.rank_tolerance < 1)) fail("rank_tolerance must be in (0, 1)");
  if (!(c.jdot_time_step > 0 && c.jdot_time_step < 1e-2)) fail("jdot_time_step must be in (0, 0.01) s");
}

WbcConfig LoadWbcConfig(const std::string& path) { return FromNode(config::LoadYamlFile(path), path); }

WbcConfig ParseWbcConfig(const std::string& yaml_text, const std::string& source_name) {
  return FromNode(config::LoadYamlString(yaml_text, source_name), source_name);
}

}  // namespace stride::wbc
