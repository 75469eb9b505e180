#include "wbc/whole_body_controller.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

#include "wbc/friction_pyramid.h"

namespace stride::wbc {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr int kNumLegs = hal::kNumLegs;
constexpr int kNumJoints = hal::kNumJoints;
constexpr int kTorqueRows = 2 * kNumJoints;
constexpr int kRowsPerFoot = 6;  // 4 pyramid rows, min and max normal force

constexpr std::array<HoLevelLayout, kNumWbcLevels> kLayout = {{
    {6, 0},                                     // 1 equations of motion (base rows)
    {0, kTorqueRows + kRowsPerFoot* kNumLegs},  // 2 torque, friction, force limits
    {3 * kNumLegs, 0},                          // 3 no motion at the contacts
    {3 + 3 + 3 * kNumLegs, 0},                  // 4 CoM, base angular, swing feet
    {3 * kNumLegs, 0},                          // 5 contact force minimisation
}};

bool InputIsFinite(const WbcInput& in) {
  bool ok = in.base.p_world_base.allFinite() && in.base.quat_world_base.allFinite() &&
            in.base.quat_world_base.norm() > 1e-6 && in.base.v_world_base.allFinite() &&
            in.base.omega_base.allFinite() && in.q.allFinite() && in.qd.allFinite() && in.p_world_com_ref.allFinite() &&
            in.v_world_com_ref.allFinite() && in.a_world_com_ref.allFinite() && in.quat_world_base_ref.allFinite() &&
            in.quat_world_base_ref.norm() > 1e-6 && in.omega_world_base_ref.allFinite() &&
            in.domega_world_base_ref.allFinite();
  for (int leg = 0; leg < kNumLegs; ++leg) {
    ok = ok && in.p_world_foot_ref[leg].allFinite() && in.v_world_foot_ref[leg].allFinite() &&
         in.a_world_foot_ref[leg].allFinite() && in.n_world_terrain[leg].allFinite() &&
         std::isfinite(in.friction_coefficient[leg]) && in.friction_coefficient[leg] >= 0 &&
         !std::isnan(in.max_normal_force[leg]);
  }
  return ok;
}

Eigen::Quaterniond ToQuaternion(const Eigen::Vector4d& wxyz) {
  return Eigen::Quaterniond(wxyz[0], wxyz[1], wxyz[2], wxyz[3]).normalized();
}

// log(R_ref R^T) as a rotation vector in the world frame.
Eigen::Vector3d OrientationError(const Eigen::Vector4d& quat_world_base_ref, const Eigen::Vector4d& quat_world_base) {
  Eigen::Quaterniond error = ToQuaternion(quat_world_base_ref) * ToQuaternion(quat_world_base).conjugate();
  if (error.w() < 0) error.coeffs() *= -1.0;
  const double sin_half = error.vec().norm();
  if (sin_half < 1e-12) return 2.0 * error.vec();
  return 2.0 * std::atan2(sin_half, error.w()) * error.vec() / sin_half;
}

}  // namespace

const char* ToString(WbcStatus status) {
  switch (status) {
    case WbcStatus::kOk: return "ok";
    case WbcStatus::kRelaxed: return "relaxed";
    case WbcStatus::kLevelFailed: return "level_failed";
    case WbcStatus::kInvalidInput: return "invalid_input";
  }
  return "?";
}

WholeBodyController::WholeBodyController(const model::RobotModel& model, const WbcConfig& config)
    : model_(model), config_(config), data_(model) {
  Validate(config_);
  HoSettings settings;
  settings.regularization = config_.regularization;
  settings.relative_regularization = config_.relative_regularization;
  settings.rank_tolerance = config_.rank_tolerance;
  hierarchy_.Configure(kNumWbcVariables, kLayout, settings);
  torque_rows_.setZero();
}

void WholeBodyController::BuildTasks(const WbcInput& in, WbcOutput& out) {
  const WbcDynamics& d = dynamics_;
  HierarchicalQp& ho = hierarchy_;

  // tau = T xi + h_j (eq 5.1)
  torque_rows_.leftCols<model::kNv>() = d.M.bottomRows<kNumJoints>();
  for (int leg = 0; leg < kNumLegs; ++leg) {
    torque_rows_.middleCols<3>(kForceOffset + 3 * leg) = -d.J_world_foot[leg].rightCols<kNumJoints>().transpose();
  }

  // 1: M_b u_dot - J_b^T f = -h_b
  Eigen::MatrixXd& A1 = ho.A(kEquationsOfMotion);
  A1.leftCols<model::kNv>() = d.M.topRows<6>();
  for (int leg = 0; leg < kNumLegs; ++leg) {
    A1.middleCols<3>(kForceOffset + 3 * leg) = -d.J_world_foot[leg].leftCols<6>().transpose();
  }
  ho.b(kEquationsOfMotion) = -d.h.head<6>();

  // 2: torque limits, friction pyramids (eq 5.3), normal force window
  Eigen::MatrixXd& D2 = ho.D(kTorqueAndForceLimits);
  Eigen::VectorXd& f2 = ho.f(kTorqueAndForceLimits);
  D2.setZero();
  const auto h_joint = d.h.tail<kNumJoints>();
  D2.topRows<kNumJoints>() = torque_rows_;
  f2.head<kNumJoints>() = config_.torque_limit - h_joint.array();
  D2.middleRows<kNumJoints>(kNumJoints) = -torque_rows_;
  f2.segment<kNumJoints>(kNumJoints) = config_.torque_limit + h_joint.array();
  const Eigen::Vector3d heading_world = d.R_world_base.col(0);
  const double mu_scale = config_.inscribed_pyramid ? 1.0 / std::sqrt(2.0) : 1.0;
  for (int leg = 0; leg < kNumLegs; ++leg) {
    const int row = kTorqueRows + kRowsPerFoot * leg;
    const int col = kForceOffset + 3 * leg;
    if (!in.stance[leg]) {
      f2.segment<kRowsPerFoot>(row).setConstant(kInf);
      continue;
    }
    const ContactFrame frame = MakeContactFrame(in.n_world_terrain[leg], heading_world);
    D2.block<4, 3>(row, col) = FrictionPyramidRows(frame, mu_scale * in.friction_coefficient[leg]);
    f2.segment<4>(row).setZero();
    const double f_max = std::min(config_.max_normal_force, in.max_normal_force[leg]);
    const double f_min = std::min(config_.min_normal_force, f_max);
    D2.block<1, 3>(row + 4, col) = -frame.n_world.transpose();
    f2[row + 4] = -f_min;
    D2.block<1, 3>(row + 5, col) = frame.n_world.transpose();
    f2[row + 5] = f_max;
  }

  // 3: J_i u_dot = -Jdot_i u for stance feet
  Eigen::MatrixXd& A3 = ho.A(kContactMotion);
  Eigen::VectorXd& b3 = ho.b(kContactMotion);
  A3.setZero();
  b3.setZero();
  for (int leg = 0; leg < kNumLegs; ++leg) {
    if (!in.stance[leg]) continue;
    A3.block<3, model::kNv>(3 * leg, 0) = d.J_world_foot[leg];
    b3.segment<3>(3 * leg) = -d.jdot_u_world_foot[leg];
  }

  // 4: CoM linear, base angular, swing feet (feed-forward + PD)
  const Eigen::Vector3d omega_world = d.R_world_base * in.base.omega_base;
  out.a_world_com_des = in.a_world_com_ref + config_.kp_com.cwiseProduct(in.p_world_com_ref - d.p_world_com) +
                        config_.kd_com.cwiseProduct(in.v_world_com_ref - d.v_world_com);
  out.domega_world_base_des =
      in.domega_world_base_ref +
      config_.kp_base_orientation.cwiseProduct(OrientationError(in.quat_world_base_ref, in.base.quat_world_base)) +
      config_.kd_base_orientation.cwiseProduct(in.omega_world_base_ref - omega_world);
  Eigen::MatrixXd& A4 = ho.A(kMotionTracking);
  Eigen::VectorXd& b4 = ho.b(kMotionTracking);
  A4.setZero();
  b4.setZero();
  const double w_com = std::sqrt(config_.weight_com_linear);
  const double w_ang = std::sqrt(config_.weight_base_angular);
  const double w_swing = std::sqrt(config_.weight_swing);
  A4.block<3, model::kNv>(0, 0) = w_com * d.J_world_com;
  b4.head<3>() = w_com * (out.a_world_com_des - d.jdot_u_world_com);
  A4.block<3, 3>(3, 3) = w_ang * Eigen::Matrix3d::Identity();
  b4.segment<3>(3) = w_ang * (d.R_world_base.transpose() * out.domega_world_base_des);
  for (int leg = 0; leg < kNumLegs; ++leg) {
    out.a_world_foot_des[leg].setZero();
    if (in.stance[leg]) continue;
    out.a_world_foot_des[leg] = in.a_world_foot_ref[leg] +
                                config_.kp_swing.cwiseProduct(in.p_world_foot_ref[leg] - d.p_world_foot[leg]) +
                                config_.kd_swing.cwiseProduct(in.v_world_foot_ref[leg] - d.v_world_foot[leg]);
    A4.block<3, model::kNv>(6 + 3 * leg, 0) = w_swing * d.J_world_foot[leg];
    b4.segment<3>(6 + 3 * leg) = w_swing * (out.a_world_foot_des[leg] - d.jdot_u_world_foot[leg]);
  }

  // 5: f = 0
  Eigen::MatrixXd& A5 = ho.A(kForceMinimization);
  A5.setZero();
  A5.rightCols<3 * kNumLegs>().setIdentity();
  ho.b(kForceMinimization).setZero();

  // swing feet have no force variables
  std::array<char, kNumWbcVariables> free{};
  std::fill(free.begin(), free.begin() + model::kNv, 1);
  for (int leg = 0; leg < kNumLegs; ++leg) {
    for (int k = 0; k < 3; ++k) free[kForceOffset + 3 * leg + k] = in.stance[leg] ? 1 : 0;
  }
  ho.SetFreeVariables(free);
}

WbcStatus WholeBodyController::Solve(const WbcInput& input, WbcOutput& output) {
  if (!InputIsFinite(input)) {
    output = WbcOutput{};
    output.status = WbcStatus::kInvalidInput;
    return output.status;
  }
  WbcDynamicsOptions options;
  options.jdot_time_step = config_.jdot_time_step;
  options.compensate_joint_damping = config_.compensate_joint_damping;
  ComputeWbcDynamics(model_, data_, input.base, input.q, input.qd, options, dynamics_);
  BuildTasks(input, output);
  const bool ok = hierarchy_.Solve();

  const Eigen::VectorXd& xi = hierarchy_.solution();
  output.u_dot = xi.head<model::kNv>();
  for (int leg = 0; leg < kNumLegs; ++leg) {
    output.f_world_foot[leg] = xi.segment<3>(kForceOffset + 3 * leg);
  }
  output.tau.noalias() = torque_rows_ * xi;
  output.tau += dynamics_.h.tail<kNumJoints>();
  bool relaxed = false;
  for (int p = 0; p < kNumWbcLevels; ++p) {
    const HoLevelReport& r = hierarchy_.report(p);
    WbcLevelResult& level = output.levels[p];
    level.status = r.status;
    level.qp_status = r.qp_status;
    level.qp_iterations = r.qp_iterations;
    level.equality_residual = r.equality_residual;
    level.max_slack = r.max_slack;
    level.max_violation = r.max_violation;
    level.null_space_dim = r.null_space_dim;
    relaxed = relaxed || r.status == HoLevelStatus::kSolvedWithSlack;
  }
  output.status = !ok ? WbcStatus::kLevelFailed : relaxed ? WbcStatus::kRelaxed : WbcStatus::kOk;
  return output.status;
}

}  // namespace stride::wbc
