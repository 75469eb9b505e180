// Base state estimation behind one interface: the simulator's ground truth (an
// ablation option, sim only) or the proprioceptive EKF (estimation/ekf_state_estimator.h),
// chosen by the controller config's `estimation.estimator`. Users read the base state
// and, where the estimator has one, its covariance; they never see which one runs.
// Real-time safe: Update and Covariance do not allocate, lock or throw.
#pragma once

#include <Eigen/Core>

#include "estimation/contact_estimator.h"
#include "hal/robot_types.h"
#include "model/robot_model.h"

namespace stride::estimation {

// Update's result. Anything but kOk means `base` must not be trusted this tick (it
// holds the last good estimate or the unchanged input).
enum class EstimateStatus {
  kOk,
  kUnavailable,    // no estimate: ground truth absent (on the robot), or not configured
  kImuInvalid,     // an IMU number is not finite: nothing fused this tick
  kImuStale,       // the IMU readings stopped changing (a hung sensor or link)
  kBadTimestep,    // state stamp not after the previous one, or a gap beyond the limit
  kInvalidJoints,  // a joint angle is not finite
  kDiverged,       // every stance foot's innovation beyond the gate for a sustained time;
                   // the filter re-anchored its feet and widened its covariance
};
const char* ToString(EstimateStatus status);  // "ok", "imu_invalid", ...

// Covariance of the base state reported by Update, in the frames of model::BaseState
// (position and velocity of the base origin in the world frame [m^2, m^2/s^2]; the
// orientation error theta [rad^2] with R_world_base = R_hat Exp(theta), base frame).
struct BaseCovariance {
  Eigen::Matrix3d p_world_base = Eigen::Matrix3d::Zero();
  Eigen::Matrix3d v_world_base = Eigen::Matrix3d::Zero();
  Eigen::Matrix3d theta_base = Eigen::Matrix3d::Zero();
};

class StateEstimator {
 public:
  virtual ~StateEstimator() = default;
  // One control tick: the estimate of the base at state.stamp_ns into `base`.
  virtual EstimateStatus Update(const hal::RobotState& state, model::BaseState& base) = 0;
  // The covariance of the last estimate; false (out untouched) for an estimator
  // without one (ground truth).
  virtual bool Covariance(BaseCovariance& /*out*/) const { return false; }
  // The foot contact estimate the last Update computed for its own use (the EKF's stance
  // flags), for the rest of the controller to share instead of estimating contacts a
  // second time; null for an estimator without one (ground truth).
  virtual const ContactEstimator* contact_estimator() const { return nullptr; }
  // Whether the last Update's contact estimate holds flags (kOk or kInitialized).
  virtual bool contact_valid() const { return false; }
};

// Copies the simulator's ground truth; kUnavailable when the state carries none
// (on the robot), so it can never be used there by mistake.
class GroundTruthEstimator final : public StateEstimator {
 public:
  EstimateStatus Update(const hal::RobotState& state, model::BaseState& base) override;
};

}  // namespace stride::estimation
