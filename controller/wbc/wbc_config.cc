#include "wbc/wbc_config.h"

#include <stdexcept>
#include <vector>

#include "config/strict_yaml.h"

namespace stride::wbc {
namespace {

Eigen::Vector3d Read3(const config::StrictMap& m, const std::string& key) {
  const std::vector<double> v = m.RequiredVector(key, 3);
  return Eigen::Vector3d(v[0], v[1], v[2]);
}

WbcConfig FromNode(const YAML::Node& root, const std::string& file) {
  const config::StrictMap top(root, file, "");
  const config::StrictMap w = top.Map("wbc");
  top.Finish();
  WbcConfig c;
  c.torque_limit = w.Required<double>("torque_limit");
  c.min_normal_force = w.Required<double>("min_normal_force");
  c.max_normal_force = w.Required<double>("max_normal_force");
  c.inscribed_pyramid = w.Required<bool>("inscribed_pyramid");
  c.kp_com = Read3(w, "kp_com");
  c.kd_com = Read3(w, "kd_com");
  c.kp_base_orientation = Read3(w, "kp_base_orientation");
  c.kd_base_orientation = Read3(w, "kd_base_orientation");
  c.kp_swing = Read3(w, "kp_swing");
  c.kd_swing = Read3(w, "kd_swing");
  c.weight_com_linear = w.Required<double>("weight_com_linear");
  c.weight_base_angular = w.Required<double>("weight_base_angular");
  c.weight_swing = w.Required<double>("weight_swing");
  c.regularization = w.Required<double>("regularization");
  c.relative_regularization = w.Required<double>("relative_regularization");
  c.rank_tolerance = w.Required<double>("rank_tolerance");
  c.jdot_time_step = w.Required<double>("jdot_time_step");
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
  for (const Eigen::Vector3d* g : {&c.kp_com, &c.kd_com, &c.kp_base_orientation,
                                   &c.kd_base_orientation, &c.kp_swing, &c.kd_swing}) {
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
