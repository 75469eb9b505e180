#include "estimation/contact_config.h"

#include "config/strict_yaml.h"

namespace stride::estimation {
namespace {

ContactEstimatorConfig ReadEstimator(const config::StrictMap& m) {
  ContactEstimatorConfig c;
  c.observer_gain_per_s = m.RequiredNumber("observer_gain_per_s", config::OpenClosed(0, 1e4));
  c.force_on_n = m.RequiredNumber("force_on_n", config::OpenClosed(0, 1e4));
  c.force_off_n = m.RequiredNumber("force_off_n", config::Closed(0, 1e4));
  c.ticks_on = m.RequiredInt("ticks_on", 1, 100);
  c.ticks_off = m.RequiredInt("ticks_off", 1, 100);
  c.max_tick_s = m.RequiredNumber("max_tick_s", config::OpenClosed(0, 1));
  c.jacobian_damping_m2 = m.RequiredNumber("jacobian_damping_m2", config::OpenClosed(0, 1));
  c.compensate_joint_damping = m.Required<bool>("compensate_joint_damping");
  m.Finish();
  m.CheckValid([&] { Validate(c); });
  return c;
}

ContactConfig FromNode(const YAML::Node& root, const std::string& file) {
  const config::StrictMap top(root, file, "");
  ContactConfig c;
  c.estimator = ReadEstimator(top.Map("contact_estimator"));
  c.touchdown = gait::ReadTouchdownConfig(top.Map("touchdown"));
  top.Finish();
  return c;
}

}  // namespace

ContactConfig LoadContactConfigFile(const std::string& path) { return FromNode(config::LoadYamlFile(path), path); }

ContactConfig LoadContactConfigString(const std::string& yaml_text, const std::string& source_name) {
  return FromNode(config::LoadYamlString(yaml_text, source_name), source_name);
}

}  // namespace stride::estimation
