#include "model/robot_model.h"

#include <algorithm>
#include <limits>
#include <vector>

#include <Eigen/Cholesky>
#include <stdexcept>

namespace stride::model {
namespace {

int RequireId(const mjModel* m, mjtObj type, const std::string& name, const std::string& file) {
  const int id = mj_name2id(m, type, name.c_str());
  if (id < 0) throw std::runtime_error(file + ": robot model has no '" + name + "'");
  return id;
}

}  // namespace

RobotModel::RobotModel(const std::string& path) {
  char error[1000] = "";
  model_ = mj_loadXML(path.c_str(), nullptr, error, sizeof(error));
  if (!model_) throw std::runtime_error(path + ": cannot load robot model: " + error);
  if (model_->nq != kNq || model_->nv != kNv) {
    mj_deleteModel(model_);
    throw std::runtime_error(path + ": expected a floating base with 12 joints (nq 19, nv 18)");
  }
  for (int j = 0; j < hal::kNumJoints; ++j) {
    const int joint = RequireId(model_, mjOBJ_JOINT, hal::kJointNames[j], path);
    if (model_->jnt_qposadr[joint] != 7 + j || model_->jnt_dofadr[joint] != 6 + j) {
      throw std::runtime_error(path + ": joint '" + hal::kJointNames[j] + "' is not in HAL order in the model");
    }
  }
  for (int l = 0; l < hal::kNumLegs; ++l) {
    const std::string leg = hal::kLegNames[l];
    foot_site_[l] = RequireId(model_, mjOBJ_SITE, leg + "_foot", path);
    haa_joint_[l] = RequireId(model_, mjOBJ_JOINT, leg + "_HAA", path);
    hfe_joint_[l] = RequireId(model_, mjOBJ_JOINT, leg + "_HFE", path);
    hip_body_[l] = RequireId(model_, mjOBJ_BODY, leg + "_hip", path);
    thigh_body_[l] = RequireId(model_, mjOBJ_BODY, leg + "_thigh", path);
    shank_body_[l] = RequireId(model_, mjOBJ_BODY, leg + "_shank", path);
  }
  base_body_ = RequireId(model_, mjOBJ_BODY, "base", path);
  for (int b = 0; b < model_->nbody; ++b) total_mass_ += model_->body_mass[b];
}

RobotModel::~RobotModel() { mj_deleteModel(model_); }

Vector12 RobotModel::KeyframeJoints(const std::string& name) const {
  const int key = mj_name2id(model_, mjOBJ_KEY, name.c_str());
  if (key < 0) throw std::runtime_error("robot model has no keyframe '" + name + "'");
  return Eigen::Map<const Vector12>(model_->key_qpos + key * model_->nq + 7);
}

double RobotModel::KeyframeBaseHeight(const std::string& name) const {
  const int key = mj_name2id(model_, mjOBJ_KEY, name.c_str());
  if (key < 0) throw std::runtime_error("robot model has no keyframe '" + name + "'");
  return model_->key_qpos[key * model_->nq + 2];
}

std::vector<std::string> RobotModel::KeyframeNames() const {
  std::vector<std::string> names;
  for (int k = 0; k < model_->nkey; ++k) names.emplace_back(mj_id2name(model_, mjOBJ_KEY, k));
  return names;
}

double RobotModel::DriveTorqueLimit() const {
  double limit = std::numeric_limits<double>::infinity();
  for (int a = 0; a < model_->nu; ++a) {
    if (!model_->actuator_ctrllimited[a]) continue;
    const double* range = model_->actuator_ctrlrange + 2 * a;
    limit = std::min({limit, -range[0], range[1]});
  }
  return limit;
}

RobotData::RobotData(const RobotModel& model) : data_(mj_makeData(model.mj())) {}
RobotData::~RobotData() { mj_deleteData(data_); }

void SetState(const RobotModel& model, RobotData& data, const BaseState& base, const Vector12& q, const Vector12& qd) {
  mjData* d = data.mj();
  Eigen::Map<Eigen::Vector3d>(d->qpos) = base.p_world_base;
  Eigen::Map<Eigen::Vector4d>(d->qpos + 3) = base.quat_world_base.normalized();
  Eigen::Map<Vector12>(d->qpos + 7) = q;
  Eigen::Map<Eigen::Vector3d>(d->qvel) = base.v_world_base;
  Eigen::Map<Eigen::Vector3d>(d->qvel + 3) = base.omega_base;
  Eigen::Map<Vector12>(d->qvel + 6) = qd;
  mj_kinematics(model.mj(), d);
  mj_comPos(model.mj(), d);
}

Eigen::Vector3d FootPosition(const RobotModel& model, const RobotData& data, int leg) {
  return Eigen::Map<const Eigen::Vector3d>(data.mj()->site_xpos + 3 * model.foot_site(leg));
}

void FootJacobian(const RobotModel& model, RobotData& data, int leg, Matrix3x18& jacobian) {
  // MuJoCo writes row-major 3 x nv
  Eigen::Matrix<double, 3, kNv, Eigen::RowMajor> rows;
  const mjtNum* point = data.mj()->site_xpos + 3 * model.foot_site(leg);
  mj_jac(model.mj(), data.mj(), rows.data(), nullptr, point, model.mj()->site_bodyid[model.foot_site(leg)]);
  jacobian = rows;
}

void GravityForces(const RobotModel& model, RobotData& data, Vector18& gravity) {
  // with zero velocity and zero acceleration, inverse dynamics is the gravity term
  mjData* d = data.mj();
  mjtNum saved[kNv];
  mju_copy(saved, d->qvel, kNv);
  mju_zero(d->qvel, kNv);
  mj_comVel(model.mj(), d);  // mj_rne reads the velocity-dependent terms from here
  mjtNum result[kNv];
  mj_rne(model.mj(), d, 0, result);
  mju_copy(d->qvel, saved, kNv);
  mj_comVel(model.mj(), d);
  gravity = Eigen::Map<const Vector18>(result);
}

Vector12 GravityCompensationTorques(const RobotModel& model, RobotData& data,
                                    const std::array<bool, hal::kNumLegs>& contact) {
  Vector18 g;
  GravityForces(model, data, g);
  // A (6 x 3k) maps stacked contact forces to base wrench rows of J_c^T
  Eigen::Matrix<double, 6, 3 * hal::kNumLegs> a = Eigen::Matrix<double, 6, 12>::Zero();
  Eigen::Matrix<double, 12, 3 * hal::kNumLegs> jt_joint = Eigen::Matrix<double, 12, 12>::Zero();
  Matrix3x18 j;
  for (int l = 0; l < hal::kNumLegs; ++l) {
    if (!contact[l]) continue;
    FootJacobian(model, data, l, j);
    a.middleCols<3>(3 * l) = j.leftCols<6>().transpose();
    jt_joint.middleCols<3>(3 * l) = j.rightCols<12>().transpose();
  }
  // minimum-norm f with A f = G_base; a small regulariser keeps it defined with < 2 feet
  const Eigen::Matrix<double, 6, 6> aat = a * a.transpose() + 1e-9 * Eigen::Matrix<double, 6, 6>::Identity();
  const Eigen::Matrix<double, 12, 1> f = a.transpose() * aat.ldlt().solve(g.head<6>());
  return g.tail<12>() - jt_joint * f;
}

Eigen::Vector3d HipPosition(const RobotModel& model, const RobotData& data, int leg) {
  return Eigen::Map<const Eigen::Vector3d>(data.mj()->xanchor + 3 * model.hfe_joint(leg));
}

double FootRadius(const RobotModel& model) {
  const int geom = mj_name2id(model.mj(), mjOBJ_GEOM, "LF_foot");
  if (geom < 0 || model.mj()->geom_type[geom] != mjGEOM_SPHERE) return 0.0;
  return model.mj()->geom_size[3 * geom];
}

Eigen::Vector3d HaaPosition(const RobotModel& model, const RobotData& data, int leg) {
  return Eigen::Map<const Eigen::Vector3d>(data.mj()->xpos + 3 * model.hip_body(leg));
}

Eigen::Vector3d ReachCentre(const RobotModel& model, const RobotData& data, int leg) {
  const Eigen::Map<const Eigen::Vector3d> p_haa(data.mj()->xanchor + 3 * model.haa_joint(leg));
  const Eigen::Map<const Eigen::Vector3d> p_hfe(data.mj()->xanchor + 3 * model.hfe_joint(leg));
  const Eigen::Map<const Eigen::Vector3d> axis(data.mj()->xaxis + 3 * model.haa_joint(leg));
  return p_haa + axis * axis.dot(p_hfe - p_haa);
}

Eigen::Vector3d ThighOrigin(const RobotModel& model, const RobotData& data, int leg) {
  return Eigen::Map<const Eigen::Vector3d>(data.mj()->xpos + 3 * model.thigh_body(leg));
}

Eigen::Vector3d ShankOrigin(const RobotModel& model, const RobotData& data, int leg) {
  return Eigen::Map<const Eigen::Vector3d>(data.mj()->xpos + 3 * model.shank_body(leg));
}

Eigen::Vector3d CenterOfMass(const RobotModel& model, const RobotData& data) {
  return Eigen::Map<const Eigen::Vector3d>(data.mj()->subtree_com + 3 * model.base_body());
}

}  // namespace stride::model
