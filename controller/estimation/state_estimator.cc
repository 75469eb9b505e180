#include "estimation/state_estimator.h"

namespace stride::estimation {

const char* ToString(EstimateStatus status) {
  switch (status) {
    case EstimateStatus::kOk: return "ok";
    case EstimateStatus::kUnavailable: return "unavailable";
    case EstimateStatus::kImuInvalid: return "imu_invalid";
    case EstimateStatus::kImuStale: return "imu_stale";
    case EstimateStatus::kBadTimestep: return "bad_timestep";
    case EstimateStatus::kInvalidJoints: return "invalid_joints";
    case EstimateStatus::kDiverged: return "diverged";
  }
  return "?";
}

EstimateStatus GroundTruthEstimator::Update(const hal::RobotState& s, model::BaseState& base) {
  if (!s.truth.valid) return EstimateStatus::kUnavailable;
  const auto& t = s.truth;
  base.p_world_base = Eigen::Vector3d(t.p_world_base[0], t.p_world_base[1], t.p_world_base[2]);
  base.quat_world_base =
      Eigen::Vector4d(t.quat_world_base[0], t.quat_world_base[1], t.quat_world_base[2], t.quat_world_base[3]);
  base.v_world_base = Eigen::Vector3d(t.v_world_base[0], t.v_world_base[1], t.v_world_base[2]);
  base.omega_base = Eigen::Vector3d(t.omega_base[0], t.omega_base[1], t.omega_base[2]);
  return EstimateStatus::kOk;
}

}  // namespace stride::estimation
