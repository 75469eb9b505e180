#include <filesystem>

#include "scenarios/parser/perturbation_options_reader.h"

namespace stride::scenario {

bool PerturbationOptions::any() const {
  return base_mass_scale != 1.0 || base_com_offset_m != std::array<double, 3>{} || payload || friction_scale != 1.0 ||
         torque_limit_scale != 1.0 || command_latency_ticks != 0 || joint_damping || joint_frictionloss ||
         !robot_model.empty();
}

PerturbationOptions ReadPerturbationOptions(const config::StrictMap& m) {
  PerturbationOptions p;
  p.base_mass_scale = m.OptionalNumber("base_mass_scale", p.base_mass_scale, config::Closed(0.5, 2.0));
  if (m.Has("base_com_offset_m")) {
    p.base_com_offset_m = m.RequiredArray<3>("base_com_offset_m", config::Closed(-0.1, 0.1));
  } else {
    m.Allow("base_com_offset_m");
  }
  if (m.Has("payload")) {
    const config::StrictMap pm = m.Map("payload");
    Payload payload;
    payload.mass_kg = pm.RequiredNumber("mass_kg", config::OpenClosed(0, 50));
    payload.p_base = pm.RequiredArray<3>("position_m", config::Closed(-0.5, 0.5));
    pm.Finish();
    p.payload = payload;
  } else {
    m.Allow("payload");
  }
  p.friction_scale = m.OptionalNumber("friction_scale", p.friction_scale, config::Closed(0.1, 2.0));
  p.torque_limit_scale = m.OptionalNumber("torque_limit_scale", p.torque_limit_scale, config::OpenClosed(0, 2.0));
  p.command_latency_ticks = m.OptionalInt("command_latency_ticks", p.command_latency_ticks, 0, 2);
  if (m.Has("joint_damping"))
    p.joint_damping = m.RequiredNumber("joint_damping", config::Closed(0, 50));
  else
    m.Allow("joint_damping");
  if (m.Has("joint_frictionloss"))
    p.joint_frictionloss = m.RequiredNumber("joint_frictionloss", config::Closed(0, 20));
  else
    m.Allow("joint_frictionloss");
  if (m.Has("robot_model")) {
    p.robot_model = m.Required<std::string>("robot_model");
    const std::filesystem::path path(p.robot_model);
    bool escapes = path.empty() || path.is_absolute();
    for (const auto& part : path) escapes |= part == "..";
    if (escapes) {
      m.Fail("robot_model", "'" + m.KeyPath("robot_model") +
                                "' must be a path inside the repository, relative to its "
                                "root (e.g. models/anymal/anymal_perturbed.xml), not '" +
                                p.robot_model + "'");
    }
  } else {
    m.Allow("robot_model");
  }
  m.Finish();
  return p;
}

}  // namespace stride::scenario
