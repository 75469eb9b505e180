// Rigid-body quantities the whole-body controller needs at one state, from the
// controller's robot model (MuJoCo model functions, no world simulation).
//
// Generalized velocity u (= qvel) follows model/robot_model.h: [v_world_base (3),
// omega_base (3, base frame), joint rates (12, HAL order)]. Equations of motion
// (thesis eq 5.1 and above it):
//
//   M(q) u_dot + h(q, u) = S^T tau + sum_i J_i(q)^T f_world_i
//
// with h = qfrc_bias (Coriolis, centrifugal, gravity) + D u when joint damping is
// compensated (the model's passive damping -D u acts on the robot), J_i the
// translational Jacobian of foot i's centre in the world frame and f_world_i the
// contact force acting on the robot at that point.
//
// Jdot u terms (MuJoCo 2.2.2 has no mj_jacDot): central difference of the point
// velocity J(q) u along the configuration path q(t) = q (+) t u (mj_integratePos,
// quaternion-aware), i.e. Jdot u = [J(q (+) du) u - J(q (-) du) u] / (2 dt) with
// O(dt^2 |u|^3) truncation error. This is the point acceleration at u_dot = 0.
#pragma once

#include <Eigen/Core>
#include <array>

#include "hal/robot_types.h"
#include "model/robot_model.h"

namespace stride::wbc {

using Matrix18 = Eigen::Matrix<double, model::kNv, model::kNv>;

struct WbcDynamics {
  Matrix18 M = Matrix18::Zero();                // mass matrix [kg, kg m, kg m^2]
  model::Vector18 h = model::Vector18::Zero();  // bias forces (+ damping) [N, N m]
  model::Vector18 u = model::Vector18::Zero();  // generalized velocity used
  Eigen::Matrix3d R_world_base = Eigen::Matrix3d::Identity();
  std::array<model::Matrix3x18, hal::kNumLegs> J_world_foot{};     // foot centre Jacobians
  std::array<Eigen::Vector3d, hal::kNumLegs> jdot_u_world_foot{};  // Jdot u [m/s^2]
  std::array<Eigen::Vector3d, hal::kNumLegs> p_world_foot{};       // [m]
  std::array<Eigen::Vector3d, hal::kNumLegs> v_world_foot{};       // J u [m/s]
  model::Matrix3x18 J_world_com = model::Matrix3x18::Zero();       // whole-robot CoM
  Eigen::Vector3d jdot_u_world_com = Eigen::Vector3d::Zero();      // [m/s^2]
  Eigen::Vector3d p_world_com = Eigen::Vector3d::Zero();           // [m]
  Eigen::Vector3d v_world_com = Eigen::Vector3d::Zero();           // [m/s]
};

struct WbcDynamicsOptions {
  double jdot_time_step = 1e-5;          // dt of the Jdot u central difference [s]
  bool compensate_joint_damping = true;  // add D u (model dof_damping) to h
};

// Sets the state on `data` (model::SetState) and fills `out`. On return `data` holds
// the nominal state (kinematics, com quantities, velocities, qM). Does not allocate.
void ComputeWbcDynamics(const model::RobotModel& model, model::RobotData& data, const model::BaseState& base,
                        const model::Vector12& q, const model::Vector12& qd, const WbcDynamicsOptions& options,
                        WbcDynamics& out);

}  // namespace stride::wbc
