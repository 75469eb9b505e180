#include "estimation/ekf_state_estimator.h"

namespace stride::estimation {

EkfStateEstimator::EkfStateEstimator(const model::RobotModel& model, const EkfConfig& ekf,
                                     const ContactEstimatorConfig& contact)
    : model_(model), data_(model) {
  contact_.Configure(model, contact);
  ekf_.Configure(model, ekf);
}

EstimateStatus EkfStateEstimator::Update(const hal::RobotState& state, model::BaseState& base) {
  // contacts first, on the last estimate of the base (orientation and velocity matter)
  model::BaseState dynamics_base = last_;
  if (!have_last_) {
    const Eigen::Quaterniond q_world_imu(state.imu.quat_world_imu[0], state.imu.quat_world_imu[1],
                                         state.imu.quat_world_imu[2], state.imu.quat_world_imu[3]);
    const Eigen::Quaterniond q_world_base = q_world_imu * ekf_.q_base_imu().conjugate();
    dynamics_base = model::BaseState{};
    if (q_world_base.norm() > 0.5) {
      const Eigen::Quaterniond q = q_world_base.normalized();
      dynamics_base.quat_world_base = Eigen::Vector4d(q.w(), q.x(), q.y(), q.z());
    }
  }
  model::Vector12 q, qd;
  for (int j = 0; j < hal::kNumJoints; ++j) {
    q[j] = state.q[j];
    qd[j] = state.qd[j];
  }
  model::SetState(model_, data_, dynamics_base, q, qd);
  const ContactEstimateStatus contact_status = contact_.Update(model_, data_, state);  // invalid: flags kept
  contact_valid_ =
      contact_status == ContactEstimateStatus::kOk || contact_status == ContactEstimateStatus::kInitialized;
  const EstimateStatus status = ekf_.Update(state, contact_.contact(), base);
  if (status == EstimateStatus::kOk || status == EstimateStatus::kDiverged) {
    last_ = base;
    have_last_ = true;
  }
  return status;
}

bool EkfStateEstimator::Covariance(BaseCovariance& out) const {
  if (!ekf_.initialized()) return false;
  ekf_.BaseCovarianceOf(out);
  return true;
}

}  // namespace stride::estimation
