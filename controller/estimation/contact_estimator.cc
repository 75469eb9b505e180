#include "estimation/contact_estimator.h"

#include <mujoco/mujoco.h>

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace stride::estimation {
namespace {

using RowMatrix18 = Eigen::Matrix<double, model::kNv, model::kNv, Eigen::RowMajor>;
using RowJacobian = Eigen::Matrix<double, 3, model::kNv, Eigen::RowMajor>;
constexpr int kMaxTicks = 1 << 20;  // hysteresis tick counters saturate here

bool AllFinite(const hal::JointVector& v) {
  for (double x : v) {
    if (!std::isfinite(x)) return false;
  }
  return true;
}

}  // namespace

const char* ToString(ContactEstimateStatus status) {
  switch (status) {
    case ContactEstimateStatus::kOk: return "ok";
    case ContactEstimateStatus::kInitialized: return "initialized";
    case ContactEstimateStatus::kNotConfigured: return "not_configured";
    case ContactEstimateStatus::kInvalidInput: return "invalid_input";
  }
  return "unknown";
}

void Validate(const ContactEstimatorConfig& c) {
  auto fail = [](const std::string& m) { throw std::invalid_argument("contact estimator config: " + m); };
  if (!(c.observer_gain_per_s > 0.0 && std::isfinite(c.observer_gain_per_s))) {
    fail("observer_gain_per_s must be > 0");
  }
  if (!(c.force_off_n >= 0.0) || !std::isfinite(c.force_on_n)) fail("force_off_n must be >= 0, force_on_n finite");
  if (!(c.force_on_n > c.force_off_n)) fail("force_on_n must be > force_off_n (hysteresis)");
  if (c.ticks_on < 1 || c.ticks_off < 1) fail("ticks_on and ticks_off must be >= 1");
  if (!(c.max_tick_s > 0.0 && std::isfinite(c.max_tick_s))) fail("max_tick_s must be > 0");
  if (!(c.jacobian_damping_m2 > 0.0 && std::isfinite(c.jacobian_damping_m2))) {
    fail("jacobian_damping_m2 must be > 0");
  }
}

void ContactEstimator::Configure(const model::RobotModel& model, const ContactEstimatorConfig& config) {
  Validate(config);
  const mjModel* m = model.mj();
  for (int leg = 0; leg < hal::kNumLegs; ++leg) {
    const std::string name = std::string(hal::kLegNames[leg]) + "_foot";
    const int geom = mj_name2id(m, mjOBJ_GEOM, name.c_str());
    if (geom < 0) throw std::runtime_error("contact estimator: robot model has no geom '" + name + "'");
    if (m->geom_bodyid[geom] != m->site_bodyid[model.foot_site(leg)]) {
      throw std::runtime_error("contact estimator: geom '" + name + "' is not on the foot site's body");
    }
    foot_geom_[leg] = geom;
    foot_radius_[leg] = m->geom_type[geom] == mjGEOM_SPHERE ? m->geom_size[3 * geom] : 0.0;
    n_world_ground_[leg] = Eigen::Vector3d::UnitZ();
  }
  config_ = config;
  configured_ = true;
  counters_ = ContactEstimatorCounters{};
  Reset();
}

void ContactEstimator::Reset() {
  initialized_ = false;
  flags_known_ = false;
  ticks_above_.fill(0);
  ticks_below_.fill(0);
  estimate_ = ContactEstimate{};
}

void ContactEstimator::SetGroundNormal(int leg, const Eigen::Vector3d& n_world) {
  if (leg < 0 || leg >= hal::kNumLegs) return;
  const double norm = n_world.norm();
  if (!std::isfinite(norm) || norm < 1e-9) return;
  n_world_ground_[leg] = n_world / norm;
}

ContactEstimateStatus ContactEstimator::Update(const model::RobotModel& model, model::RobotData& data,
                                               const hal::RobotState& state) {
  if (!configured_) return ContactEstimateStatus::kNotConfigured;
  const mjModel* m = model.mj();
  mjData* d = data.mj();
  estimate_.touched_down.fill(false);
  estimate_.lifted_off.fill(false);
  const Eigen::Map<const model::Vector18> u(d->qvel);
  if (!AllFinite(state.tau) || !u.allFinite() ||
      !Eigen::Map<const Eigen::Matrix<double, model::kNq, 1>>(d->qpos).allFinite()) {
    ++counters_.invalid_inputs;
    initialized_ = false;
    return ContactEstimateStatus::kInvalidInput;
  }
  ++counters_.updates;

  // rigid-body terms at this tick: M (eq 1), h, and beta = S^T tau - h - D u
  mj_comVel(m, d);
  mj_crb(m, d);
  RowMatrix18 M_rows;
  mj_fullM(m, M_rows.data(), d->qM);
  const Matrix18 M = M_rows;
  mjtNum bias[model::kNv];
  mj_rne(m, d, 0, bias);
  model::Vector18 beta = -Eigen::Map<const model::Vector18>(bias);
  for (int j = 0; j < hal::kNumJoints; ++j) beta[6 + j] += state.tau[j];
  if (config_.compensate_joint_damping) {
    beta -= Eigen::Map<const model::Vector18>(m->dof_damping).cwiseProduct(u);
  }

  // observer, eq (3)-(5); quasi-static start
  const double dt = (state.stamp_ns - stamp_prev_ns_) * 1e-9;
  const bool initialize = !initialized_ || !(dt > 0.0) || dt > config_.max_tick_s;
  model::Vector18& r = estimate_.residual;
  if (initialize) {
    r = -beta;
    ++counters_.initializations;
  } else {
    model::Vector18 tau_ext;
    tau_ext.noalias() = (0.5 / dt) * ((M + M_prev_) * (u - u_prev_));
    tau_ext -= 0.5 * (beta + beta_prev_);
    const double gamma = 1.0 - std::exp(-config_.observer_gain_per_s * dt);
    r += gamma * (tau_ext - r);
  }
  M_prev_ = M;
  u_prev_ = u;
  beta_prev_ = beta;
  stamp_prev_ns_ = state.stamp_ns;
  initialized_ = true;

  // foot forces from the leg rows, eq (6)
  estimate_.unexplained_base_wrench = r.head<6>();
  RowJacobian J_rows;
  for (int leg = 0; leg < hal::kNumLegs; ++leg) {
    const int site = model.foot_site(leg);
    const Eigen::Vector3d p_contact =
        Eigen::Map<const Eigen::Vector3d>(d->site_xpos + 3 * site) - foot_radius_[leg] * n_world_ground_[leg];
    mj_jac(m, d, J_rows.data(), nullptr, p_contact.data(), m->site_bodyid[site]);
    const Eigen::Matrix3d J_leg = J_rows.block<3, 3>(0, 6 + 3 * leg);
    const Eigen::Matrix3d A = J_leg * J_leg.transpose() + config_.jacobian_damping_m2 * Eigen::Matrix3d::Identity();
    const Eigen::Vector3d f = A.ldlt().solve(J_leg * r.segment<3>(6 + 3 * leg));
    estimate_.f_world_foot[leg] = f;
    estimate_.normal_force[leg] = n_world_ground_[leg].dot(f);
    estimate_.unexplained_base_wrench.noalias() -= J_rows.leftCols<6>().transpose() * f;
  }
  UpdateFlags();
  return initialize ? ContactEstimateStatus::kInitialized : ContactEstimateStatus::kOk;
}

void ContactEstimator::UpdateFlags() {
  for (int leg = 0; leg < hal::kNumLegs; ++leg) {
    const double fn = estimate_.normal_force[leg];
    ticks_above_[leg] = fn > config_.force_on_n ? std::min(ticks_above_[leg] + 1, kMaxTicks) : 0;
    ticks_below_[leg] = fn < config_.force_off_n ? std::min(ticks_below_[leg] + 1, kMaxTicks) : 0;
    bool& contact = estimate_.contact[leg];
    if (!flags_known_) {
      contact = fn > config_.force_on_n;
      continue;
    }
    if (!contact && ticks_above_[leg] >= config_.ticks_on) {
      contact = true;
      estimate_.touched_down[leg] = true;
      ++counters_.touchdowns[leg];
    } else if (contact && ticks_below_[leg] >= config_.ticks_off) {
      contact = false;
      estimate_.lifted_off[leg] = true;
      ++counters_.liftoffs[leg];
    }
  }
  flags_known_ = true;
}

}  // namespace stride::estimation
