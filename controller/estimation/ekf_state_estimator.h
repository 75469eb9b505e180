// The proprioceptive StateEstimator: the contact estimator (estimation/contact_estimator.h,
// foot forces from the measured joint torques with hysteresis) gives the stance flags,
// the kinematic-inertial EKF (estimation/kinematic_inertial_ekf.h) fuses IMU and leg
// kinematics with them. The contact estimator needs the base velocity and orientation
// for the dynamics: it gets the previous tick's estimate (before the first estimate the
// IMU's attitude, at rest), one tick (2.5 ms) old.
//
// Lifecycle: the constructor allocates and may throw (invalid configs); Update is
// real-time safe (no allocation, no lock, no throw).
#pragma once

#include <array>

#include "estimation/contact_estimator.h"
#include "estimation/ekf_config.h"
#include "estimation/kinematic_inertial_ekf.h"
#include "estimation/state_estimator.h"

namespace stride::estimation {

class EkfStateEstimator final : public StateEstimator {
 public:
  // `model` must outlive the estimator.
  EkfStateEstimator(const model::RobotModel& model, const EkfConfig& ekf, const ContactEstimatorConfig& contact);

  EstimateStatus Update(const hal::RobotState& state, model::BaseState& base) override;
  bool Covariance(BaseCovariance& out) const override;

  const KinematicInertialEkf& filter() const { return ekf_; }
  // the contact estimate of the last Update (also the control loop's, see StateEstimator)
  const ContactEstimator* contact_estimator() const override { return &contact_; }
  bool contact_valid() const override { return contact_valid_; }

 private:
  const model::RobotModel& model_;
  model::RobotData data_;
  ContactEstimator contact_;
  KinematicInertialEkf ekf_;
  model::BaseState last_;
  bool have_last_ = false;
  bool contact_valid_ = false;
};

}  // namespace stride::estimation
