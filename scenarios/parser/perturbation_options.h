// Model and environment perturbations of the simulated robot (scenario
// `sim: perturbations:`), for robustness tests: stride-sim changes its MuJoCo model
// after loading the scene (sim/model_perturbation.h) and delays commands in its drive
// path (sim/sim_world.h); stride-controller keeps its own unperturbed model, so each
// option is a mismatch between what the controller believes and what the robot is.
// Every field's default is "no change"; an absent section changes nothing.
#pragma once

#include <array>
#include <optional>
#include <string>

namespace stride::scenario {

// A point mass rigidly attached to the base (a payload strapped on).
struct Payload {
  double mass_kg = 0.0;            // kg, (0, 50]
  std::array<double, 3> p_base{};  // m, its position in the base frame, each in [-0.5, 0.5]
};

struct PerturbationOptions {
  // the base body's mass and rotational inertia times this (uniform density): [0.5, 2]
  double base_mass_scale = 1.0;
  // added to the base body's centre of mass, base frame: m, each in [-0.1, 0.1]
  std::array<double, 3> base_com_offset_m{};
  std::optional<Payload> payload;
  // the sliding friction coefficient of every geom times this, terrain and feet alike
  // (a foot contact takes the foot's coefficient, its geom has the higher priority): [0.1, 2]
  double friction_scale = 1.0;
  // each drive's torque limit (sim.drive.torque_limit) times this: (0, 2]
  double torque_limit_scale = 1.0;
  // control periods by which every command reaches the drives late (transport delay,
  // deterministic in lock-step): 0, 1 or 2
  int command_latency_ticks = 0;
  // the leg joints' viscous damping [N m s/rad, 0..50] and dry friction (MuJoCo
  // frictionloss) [N m, 0..20] in place of the model's; absent: the model's own
  std::optional<double> joint_damping;
  std::optional<double> joint_frictionloss;
  // the robot MJCF the simulator includes in the scene, relative to the repository root,
  // in place of models/anymal/anymal.xml (which the controller keeps): same joint, foot,
  // base and IMU names, other masses, inertias or geometry. Its actuators are ignored:
  // stride-sim applies its own drive model to the joints (sim_world.h).
  std::string robot_model;  // empty: the controller's model file

  bool any() const;
};

inline constexpr const char* kDefaultRobotModel = "models/anymal/anymal.xml";

}  // namespace stride::scenario
