#include "wbc/wbc_dynamics.h"

#include <mujoco/mujoco.h>

namespace stride::wbc {
namespace {

using RowJacobian = Eigen::Matrix<double, 3, model::kNv, Eigen::RowMajor>;

// Foot-centre and CoM Jacobians at the kinematics currently in `d`.
void Jacobians(const model::RobotModel& model, mjData* d, std::array<model::Matrix3x18, hal::kNumLegs>& J_foot,
               model::Matrix3x18& J_com) {
  const mjModel* m = model.mj();
  RowJacobian rows;
  for (int leg = 0; leg < hal::kNumLegs; ++leg) {
    const int site = model.foot_site(leg);
    mj_jac(m, d, rows.data(), nullptr, d->site_xpos + 3 * site, m->site_bodyid[site]);
    J_foot[leg] = rows;
  }
  mj_jacSubtreeCom(m, d, rows.data(), model.base_body());
  J_com = rows;
}

}  // namespace

void ComputeWbcDynamics(const model::RobotModel& model, model::RobotData& data, const model::BaseState& base,
                        const model::Vector12& q, const model::Vector12& qd, const WbcDynamicsOptions& options,
                        WbcDynamics& out) {
  const mjModel* m = model.mj();
  mjData* d = data.mj();
  model::SetState(model, data, base, q, qd);
  Eigen::Matrix<double, model::kNq, 1> qpos0 = Eigen::Map<const Eigen::Matrix<double, model::kNq, 1>>(d->qpos);
  out.u = Eigen::Map<const model::Vector18>(d->qvel);

  // Jdot u by central differences of the point velocities along q (+) t u
  std::array<model::Matrix3x18, hal::kNumLegs> J_foot;
  model::Matrix3x18 J_com;
  const double dt = options.jdot_time_step;
  for (int leg = 0; leg < hal::kNumLegs; ++leg) out.jdot_u_world_foot[leg].setZero();
  out.jdot_u_world_com.setZero();
  for (const double sign : {1.0, -1.0}) {
    Eigen::Map<Eigen::Matrix<double, model::kNq, 1>>(d->qpos) = qpos0;
    mj_integratePos(m, d->qpos, d->qvel, sign * dt);
    mj_kinematics(m, d);
    mj_comPos(m, d);
    Jacobians(model, d, J_foot, J_com);
    const double scale = sign / (2.0 * dt);
    for (int leg = 0; leg < hal::kNumLegs; ++leg) {
      out.jdot_u_world_foot[leg].noalias() += scale * (J_foot[leg] * out.u);
    }
    out.jdot_u_world_com.noalias() += scale * (J_com * out.u);
  }

  // nominal state: kinematics, velocities, mass matrix, bias forces
  Eigen::Map<Eigen::Matrix<double, model::kNq, 1>>(d->qpos) = qpos0;
  mj_kinematics(m, d);
  mj_comPos(m, d);
  mj_comVel(m, d);
  mj_crb(m, d);
  Eigen::Matrix<double, model::kNv, model::kNv, Eigen::RowMajor> M_rows;
  mj_fullM(m, M_rows.data(), d->qM);
  out.M = M_rows;
  mjtNum bias[model::kNv];
  mj_rne(m, d, 0, bias);
  out.h = Eigen::Map<const model::Vector18>(bias);
  if (options.compensate_joint_damping) {
    out.h += Eigen::Map<const model::Vector18>(m->dof_damping).cwiseProduct(out.u);
  }

  Jacobians(model, d, out.J_world_foot, out.J_world_com);
  out.R_world_base = Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(d->xmat + 9 * model.base_body());
  for (int leg = 0; leg < hal::kNumLegs; ++leg) {
    out.p_world_foot[leg] = model::FootPosition(model, data, leg);
    out.v_world_foot[leg].noalias() = out.J_world_foot[leg] * out.u;
  }
  out.p_world_com = Eigen::Map<const Eigen::Vector3d>(d->subtree_com + 3 * model.base_body());
  out.v_world_com.noalias() = out.J_world_com * out.u;
}

}  // namespace stride::wbc
