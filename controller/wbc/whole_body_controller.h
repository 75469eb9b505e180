// Whole-body controller: hierarchical optimisation of thesis ch. 5 (Table 5.1).
//
// Decision vector xi = [u_dot (18); f_LF; f_RF; f_LH; f_RH] (3 each, world frame, force
// of the ground on the robot at the foot centre). Feet not in stance have no force
// variables (they are fixed at 0). Priorities (1 highest), each solved in the null space
// of the equality tasks above it (wbc/hierarchical_qp.h):
//
//   1  floating-base equations of motion:  M_b u_dot + h_b = J_b^T f        (6 rows)
//   2  torque limits   |M_j u_dot + h_j - J_j^T f| <= torque_limit           (24 rows)
//      friction pyramids in each foot's terrain frame (eq 5.3, wbc/friction_pyramid.h)
//      force modulation  min_normal_force <= n_i'f_i <= max_normal_force_i
//   3  no motion at the contacts:  J_i u_dot + Jdot_i u = 0       (stance feet)
//   4  CoM linear motion:   J_com u_dot + Jdot_com u = a_world_com_des
//      base angular motion: omega_dot_base = R_world_base^T domega_world_base_des
//      swing legs:          J_i u_dot + Jdot_i u = a_world_foot_des_i  (swing feet)
//   5  contact force minimisation: f = 0
//
// Joint torques from the joint rows of the equations of motion (eq 5.1):
//   tau = M_j u_dot* + h_j - J_j^T f*     (J_j: joint columns of the stacked J_i)
// with h from wbc/wbc_dynamics.h (bias forces, plus the model's joint damping when
// compensate_joint_damping). Desired task accelerations (world frame):
//   a_world_com_des   = a_ref + kp_com (p_ref - p_com) + kd_com (v_ref - v_com)
//   domega_world_des  = domega_ref + kp_ori log(R_ref R^T) + kd_ori (omega_ref - omega)
//   a_world_foot_des  = a_ref + kp_swing (p_ref - p_foot) + kd_swing (v_ref - v_foot)
//
// Lifecycle: the constructor allocates (it may throw std::invalid_argument for a bad
// config); Solve() never allocates and never throws, and reports a status per level.
// Not thread-safe: one controller per control thread.
#pragma once

#include <Eigen/Core>
#include <array>
#include <limits>

#include "hal/robot_types.h"
#include "model/robot_model.h"
#include "wbc/hierarchical_qp.h"
#include "wbc/wbc_config.h"
#include "wbc/wbc_dynamics.h"

namespace stride::wbc {

inline constexpr int kNumWbcLevels = 5;
inline constexpr int kNumWbcVariables = model::kNv + 3 * hal::kNumLegs;  // 30
inline constexpr int kForceOffset = model::kNv;                          // f_i at 18 + 3 i

enum WbcLevel : int {
  kEquationsOfMotion = 0,
  kTorqueAndForceLimits = 1,
  kContactMotion = 2,
  kMotionTracking = 3,
  kForceMinimization = 4,
};

enum class WbcStatus {
  kOk,            // every level solved; no priority-2 constraint needed a slack
  kRelaxed,       // solved, but a torque / friction / force limit had to be relaxed
  kLevelFailed,   // a level's QP failed (that level left out); outputs still usable
  kInvalidInput,  // non-finite input; outputs are zero torques
};

const char* ToString(WbcStatus status);

// Everything the control pipeline fills per tick. World frame unless named otherwise.
struct WbcInput {
  // measured state (estimator)
  model::BaseState base;
  model::Vector12 q = model::Vector12::Zero();   // [rad], HAL order
  model::Vector12 qd = model::Vector12::Zero();  // [rad/s]
  // contact schedule: true = stance (force variables, no-motion task), false = swing
  std::array<bool, hal::kNumLegs> stance{true, true, true, true};
  // CoM linear motion reference [m, m/s, m/s^2]
  Eigen::Vector3d p_world_com_ref = Eigen::Vector3d::Zero();
  Eigen::Vector3d v_world_com_ref = Eigen::Vector3d::Zero();
  Eigen::Vector3d a_world_com_ref = Eigen::Vector3d::Zero();
  // base orientation reference (w x y z) and angular motion [rad/s, rad/s^2]
  Eigen::Vector4d quat_world_base_ref{1.0, 0.0, 0.0, 0.0};
  Eigen::Vector3d omega_world_base_ref = Eigen::Vector3d::Zero();
  Eigen::Vector3d domega_world_base_ref = Eigen::Vector3d::Zero();
  // swing-foot references (used for legs with stance == false) [m, m/s, m/s^2]
  std::array<Eigen::Vector3d, hal::kNumLegs> p_world_foot_ref{};
  std::array<Eigen::Vector3d, hal::kNumLegs> v_world_foot_ref{};
  std::array<Eigen::Vector3d, hal::kNumLegs> a_world_foot_ref{};
  // terrain at each foot: normal (eq 5.3; flat ground until perception provides it)
  std::array<Eigen::Vector3d, hal::kNumLegs> n_world_terrain{Eigen::Vector3d::UnitZ(), Eigen::Vector3d::UnitZ(),
                                                             Eigen::Vector3d::UnitZ(), Eigen::Vector3d::UnitZ()};
  std::array<double, hal::kNumLegs> friction_coefficient{0.6, 0.6, 0.6, 0.6};  // mu [-]
  // force modulation: per-foot cap on n'f [N], min'ed with the config's cap; ramp it
  // down to unload a foot that is about to lift off (it is raised to min_normal_force)
  std::array<double, hal::kNumLegs> max_normal_force{
      std::numeric_limits<double>::infinity(), std::numeric_limits<double>::infinity(),
      std::numeric_limits<double>::infinity(), std::numeric_limits<double>::infinity()};
};

struct WbcLevelResult {
  HoLevelStatus status = HoLevelStatus::kFailed;
  qp::QpStatus qp_status = qp::QpStatus::kOptimal;
  int qp_iterations = 0;
  double equality_residual = 0.0;  // |task rows (A xi - b)| at the result (weighted)
  double max_slack = 0.0;          // largest relaxation of the level's inequalities
  double max_violation = 0.0;      // largest violation of its inequalities at the result
  int null_space_dim = 0;          // freedom left after the level
};

struct WbcOutput {
  WbcStatus status = WbcStatus::kInvalidInput;
  model::Vector12 tau = model::Vector12::Zero();              // eq 5.1 [N m], HAL order
  model::Vector18 u_dot = model::Vector18::Zero();            // generalized accelerations (qvel order)
  std::array<Eigen::Vector3d, hal::kNumLegs> f_world_foot{};  // [N], zero for swing feet
  std::array<WbcLevelResult, kNumWbcLevels> levels{};
  // the task accelerations that were commanded (after feed-forward + PD)
  Eigen::Vector3d a_world_com_des = Eigen::Vector3d::Zero();        // [m/s^2]
  Eigen::Vector3d domega_world_base_des = Eigen::Vector3d::Zero();  // [rad/s^2]
  std::array<Eigen::Vector3d, hal::kNumLegs> a_world_foot_des{};    // [m/s^2]
};

class WholeBodyController {
 public:
  // Keeps a reference to `model` (must outlive the controller). Allocates.
  WholeBodyController(const model::RobotModel& model, const WbcConfig& config);

  // One control tick. Never allocates, never throws.
  WbcStatus Solve(const WbcInput& input, WbcOutput& output);

  const WbcConfig& config() const { return config_; }
  // Rigid-body quantities of the last Solve (for logging and tests).
  const WbcDynamics& dynamics() const { return dynamics_; }
  const HierarchicalQp& hierarchy() const { return hierarchy_; }

 private:
  void BuildTasks(const WbcInput& input, WbcOutput& output);

  const model::RobotModel& model_;
  WbcConfig config_;
  model::RobotData data_;
  WbcDynamics dynamics_;
  HierarchicalQp hierarchy_;
  Eigen::Matrix<double, hal::kNumJoints, kNumWbcVariables> torque_rows_;  // tau = T xi + h_j
};

}  // namespace stride::wbc
