#include "app/estimator_summary.h"

#include <array>
#include <cmath>

#include "estimation/ekf_state_estimator.h"

namespace stride::app {

void AddEstimatorSummary(const ControlLoop& loop, nlohmann::ordered_json& j) {
  const auto* ekf = dynamic_cast<const estimation::EkfStateEstimator*>(&loop.estimator());
  j["estimator"] = ekf ? "ekf" : "ground_truth";
  j["estimator_last_failure"] = estimation::ToString(loop.last_estimate_failure());
  if (ekf == nullptr) return;
  const estimation::EkfCounters& c = ekf->filter().counters();
  j["estimator_updates"] = c.updates;
  j["estimator_initializations"] = c.initializations;
  j["estimator_imu_invalid"] = c.imu_invalid;
  j["estimator_imu_stale"] = c.imu_stale;
  j["estimator_bad_timesteps"] = c.bad_timesteps;
  j["estimator_invalid_joints"] = c.invalid_joints;
  j["estimator_divergences"] = c.divergences;
  j["estimator_gate_rejections"] = c.gate_rejections;
  j["estimator_slip_reanchors"] = c.slip_reanchors;
  j["estimator_touchdowns"] = c.touchdowns;
  // 1-sigma of the last estimate: position and yaw grow (unobservable), the rest is bounded
  estimation::BaseCovariance cov;
  if (ekf->Covariance(cov)) {
    const auto sigma = [](const Eigen::Matrix3d& m) {
      return std::array<double, 3>{std::sqrt(m(0, 0)), std::sqrt(m(1, 1)), std::sqrt(m(2, 2))};
    };
    j["estimator_position_std_m"] = sigma(cov.p_world_base);
    j["estimator_velocity_std_mps"] = sigma(cov.v_world_base);
    j["estimator_attitude_std_rad"] = sigma(cov.theta_base);
  }
}

}  // namespace stride::app
