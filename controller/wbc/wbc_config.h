// Configuration of the whole-body controller (thesis ch. 5), one strict config struct.
// Shipped values: config/wbc/wbc.yaml. Every key is required there; a missing, unknown
// or mistyped key is a config::ConfigError naming file:line:key.
// Not real-time safe (reads a file, allocates).
#pragma once

#include <Eigen/Core>
#include <string>

namespace stride::wbc {

struct WbcConfig {
  // priority 2: torque limits, contact force limits
  double torque_limit = 80.0;        // |tau_j| <= limit [N m] (ANYdrive continuous), > 0
  double min_normal_force = 10.0;    // stance feet: n'f >= this [N], >= 0
  double max_normal_force = 1000.0;  // stance feet: n'f <= this [N] (see WbcInput too), > min
  bool inscribed_pyramid = false;    // use mu / sqrt(2) so the pyramid lies inside the cone
  // priority 4: desired accelerations = feed-forward + PD (diagonal gains, world axes), >= 0
  Eigen::Vector3d kp_com{100.0, 100.0, 100.0};               // [1/s^2]
  Eigen::Vector3d kd_com{20.0, 20.0, 20.0};                  // [1/s]
  Eigen::Vector3d kp_base_orientation{100.0, 100.0, 100.0};  // [1/s^2]
  Eigen::Vector3d kd_base_orientation{20.0, 20.0, 20.0};     // [1/s]
  Eigen::Vector3d kp_swing{400.0, 400.0, 400.0};             // [1/s^2]
  Eigen::Vector3d kd_swing{40.0, 40.0, 40.0};                // [1/s]
  // relative weights of the priority-4 tasks (row scale sqrt(weight)) [-], > 0
  double weight_com_linear = 1.0;
  double weight_base_angular = 1.0;
  double weight_swing = 1.0;
  // numerics
  double regularization = 1e-8;            // absolute Hessian regulariser of every level, > 0
  double relative_regularization = 1e-10;  // ... times the largest Hessian diagonal, >= 0
  double rank_tolerance = 1e-9;            // null-space rank threshold (relative pivot), (0, 1)
  double jdot_time_step = 1e-5;            // [s] central difference step for Jdot u, (0, 0.01)
  bool compensate_joint_damping = true;    // h includes the model's joint damping D u

  bool operator==(const WbcConfig&) const = default;
};

// Throws std::invalid_argument naming the field when a value is out of range.
void Validate(const WbcConfig& config);

// Reads and validates a strict YAML file (see config/wbc/wbc.yaml).
WbcConfig LoadWbcConfig(const std::string& path);
WbcConfig ParseWbcConfig(const std::string& yaml_text, const std::string& source_name);

}  // namespace stride::wbc
