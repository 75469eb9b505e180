// Proprioceptive base state estimation: the extended Kalman filter of Bloesch et al.
// 2012 (RSS), fusing the IMU (prediction) with the leg kinematics of the stance feet
// (measurement). State, equations and Jacobians: estimation/ekf_model.h. Observable:
// velocity, roll, pitch, the biases (with enough motion); position and yaw drift.
//
// Per Update (one control tick, dt from the state stamps):
//   1. checks: IMU finite (else kImuInvalid), joints finite (kInvalidJoints), IMU
//      readings changing (kImuStale after imu_stale_ticks identical ones), dt in
//      (0, max_dt_s] (kBadTimestep; a gap re-initialises velocity and biases' covariance);
//      a failed check fuses nothing and leaves `base` as it was.
//   2. prediction (P1)-(P3) with the previous tick's IMU sample (the one held over dt).
//      Impacts: the velocity variance also grows by (accel_change_noise_gain dt df)^2,
//      df = the larger of |f_k - f_k-1|, |f_k+1 - f_k| for the held sample f_k, less what
//      the white noise explains (4 sqrt(2) sigma_f / sqrt(dt), p = 0.999). An IMU that
//      point-samples once per tick (no integrating output; stride-sim did until session
//      10, it now averages over the period) turns a touch-down spike of one physics step
//      into a velocity jump of spike x dt (or misses it); with the white-noise density
//      alone the filter trusted its velocity so much that it explained the feet drifting
//      away with yaw and position (lateral_walk_step: 7 deg and 12 cm in 0.1 s).
//   3. contact changes (stance flags from the caller, e.g. estimation::ContactEstimator):
//      a foot entering stance is re-initialised from kinematics, p_i = r + R s~_i, with
//      covariance touchdown_foot_std_m^2 I and no correlation; a foot leaving stance is
//      decorrelated and left out of the measurements.
//   4. gate: for every other stance foot the innovation y_i = s~_i - s_i(x) with
//      S_i = H_i P H_i^T + R_i, R_i = J_i sigma_q^2 J_i^T + sigma_k^2 I (J_i = d s~_i / d q,
//      3 x 3, the leg Jacobian in the I frame); y_i^T S_i^-1 y_i > innovation_gate_chi2
//      rejects the foot (counted). A foot rejected slip_reanchor_ticks times in a row
//      while another stance foot passes has slipped: re-anchored as in 3 (counted).
//   5. update: the accepted feet (and those that touched down) in turn, the state
//      corrected on the manifold (ekf_model.h BoxPlus), P = P - K S K^T.
//   6. divergence: every measured stance foot rejected for divergence_time_s in a row
//      (no foot agrees with the filter) -> counted, every stance foot re-anchored,
//      velocity and bias covariance back to their initial values, kDiverged.
// Rolling feet: the foot spheres roll with their shanks, so a stance foot's centre is not
// still: the prediction moves it by dt w_foot x (r_f up), w_foot = the base rate (gyro less
// bias) plus the shank's rate from the joint rates (rolling without slip on flat ground; F
// and Q leave this small term's dependence on theta and b_w out). A centre-fixed model
// reads the rolling (r_f per radian of shank pitch, about 5 % of the distance on the 0.4 m/s
// trot) as a 5 % too slow base.
// The IMU's pose on the base is the robot model's `imu` site (models/anymal/anymal.xml);
// a model without one gets the base origin and frame. Gravity is the model's.
//
// Known limits (tests/estimation): the gate works per tick, so a slow creep of a stance
// foot (below about 0.5 m/s with the shipped noise) is not rejected and partly pulls the
// velocity (up to 0.1 m/s for a 0.5 m/s creep); a fast skid (2 m/s) is rejected and
// re-anchored. NEES is consistent with a tight initial tilt prior (0.002 rad); with the
// shipped 0.02 rad next to the 0.1 m/s^2 accelerometer bias prior, the tilt / horizontal
// bias pair that standing cannot separate comes out overconfident (NEES about 26 for 15 dof).
//
// Lifecycle: Configure (allocates, may throw) -> Reset -> Update per tick. Update,
// Reset and the accessors are real-time safe: no allocation, no lock, no throw.
#pragma once

#include <array>
#include <cstdint>
#include <memory>

#include "estimation/ekf_config.h"
#include "estimation/ekf_model.h"
#include "estimation/state_estimator.h"
#include "hal/robot_types.h"
#include "model/robot_model.h"

namespace stride::estimation {

struct EkfCounters {
  std::uint64_t updates = 0;          // ticks fused (prediction + measurements)
  std::uint64_t initializations = 0;  // first tick after Configure / Reset
  std::uint64_t imu_invalid = 0;
  std::uint64_t imu_stale = 0;
  std::uint64_t bad_timesteps = 0;
  std::uint64_t invalid_joints = 0;
  std::uint64_t divergences = 0;
  std::array<std::uint64_t, hal::kNumLegs> touchdowns{};
  std::array<std::uint64_t, hal::kNumLegs> gate_rejections{};  // foot measurements rejected
  std::array<std::uint64_t, hal::kNumLegs> slip_reanchors{};
};

// What the last Update saw, per foot.
struct EkfTickInfo {
  std::array<bool, hal::kNumLegs> stance{};
  std::array<bool, hal::kNumLegs> accepted{};        // measurement fused
  std::array<double, hal::kNumLegs> mahalanobis2{};  // y^T S^-1 y of the gate (0 when not gated)
  double all_rejected_s = 0.0;                       // current run of ticks with no foot accepted [s]
};

class KinematicInertialEkf {
 public:
  // Checks the config (std::invalid_argument), reads the IMU site, the foot radius and
  // gravity from the model, allocates the kinematics workspace. Zeroes the counters,
  // then Reset(). `model` must outlive the filter.
  void Configure(const model::RobotModel& model, const EkfConfig& config);
  // The next Update initialises: attitude from the IMU's quaternion (an IMU without an
  // attitude output reports all zeros: roll and pitch from the accelerometer's gravity,
  // yaw 0), x = y = 0, the height that puts the stance feet's sphere bottoms on z = 0
  // (no foot in stance: the lowest foot's), velocity and biases 0.
  void Reset();
  // The next Update initialises at this base pose and velocity instead (biases 0).
  void Reset(const model::BaseState& initial);

  // One control tick: fuses state.imu, state.q and `stance` (per leg, HAL order) at
  // state.stamp_ns and writes the base estimate. kOk and kDiverged write `base`;
  // kUnavailable when not configured; see the header comment for the rest.
  EstimateStatus Update(const hal::RobotState& state, const std::array<bool, hal::kNumLegs>& stance,
                        model::BaseState& base);

  // Covariance of the base estimate (estimation/state_estimator.h), from P.
  void BaseCovarianceOf(BaseCovariance& out) const;
  const EkfState& state() const { return x_; }
  const EkfMatrix& covariance() const { return P_; }  // of dx, ekf_model.h order
  const EkfCounters& counters() const { return counters_; }
  const EkfTickInfo& tick_info() const { return info_; }
  const EkfConfig& config() const { return config_; }
  bool initialized() const { return initialized_; }
  // The IMU's mounting on the base, from the model.
  const Eigen::Vector3d& r_base_imu() const { return r_base_imu_; }
  const Eigen::Quaterniond& q_base_imu() const { return q_base_imu_; }

  // For tests and tools: overwrite the state (e.g. to inject an error). Real-time safe.
  void SetState(const EkfState& x) { x_ = x; }

 private:
  struct LegKinematics {
    Eigen::Vector3d s_imu_foot;                                 // s~_i [m], I frame
    Eigen::Matrix3d jacobian;                                   // d s~_i / d q_leg [m/rad], I frame
    Eigen::Vector3d omega_base_foot = Eigen::Vector3d::Zero();  // foot (shank) rate rel. base [rad/s], B frame
  };
  void Kinematics(const hal::RobotState& state);
  void Initialize(const hal::RobotState& state, const std::array<bool, hal::kNumLegs>& stance);
  Eigen::Quaterniond InitialAttitude(const hal::ImuReading& imu) const;
  void Predict(double dt, const std::array<bool, hal::kNumLegs>& stance, double accel_change);
  void AnchorFoot(int leg);
  void ResetBlock(int index, double variance);
  // y, S of foot `leg` at the current state; returns y^T S^-1 y
  double Innovation(int leg, Eigen::Vector3d& y, Eigen::Matrix3d& S, EkfMeasurementJacobian& H) const;
  void FuseFoot(int leg);
  void WriteBase(model::BaseState& base) const;
  bool ImuRepeated(const hal::ImuReading& imu) const;

  const model::RobotModel* model_ = nullptr;
  std::unique_ptr<model::RobotData> data_;
  EkfConfig config_;
  EkfNoise noise_;
  Eigen::Vector3d g_world_ = Eigen::Vector3d(0, 0, -9.81);
  Eigen::Vector3d r_base_imu_ = Eigen::Vector3d::Zero();
  Eigen::Quaterniond q_base_imu_ = Eigen::Quaterniond::Identity();
  std::array<double, hal::kNumLegs> foot_radius_{};

  bool initialized_ = false;
  bool have_initial_ = false;
  model::BaseState initial_;
  EkfState x_;
  EkfMatrix P_ = EkfMatrix::Identity();
  EkfMatrix F_ = EkfMatrix::Identity();  // workspace
  EkfMatrix Q_ = EkfMatrix::Zero();      // workspace
  ImuSample imu_prev_;
  Eigen::Vector3d accel_before_prev_ = Eigen::Vector3d::Zero();  // the sample before imu_prev_
  bool have_accel_before_prev_ = false;
  hal::ImuReading imu_raw_prev_;
  int imu_repeats_ = 0;
  std::int64_t stamp_prev_ns_ = 0;
  std::array<bool, hal::kNumLegs> stance_prev_{};
  std::array<int, hal::kNumLegs> rejected_in_row_{};
  std::array<LegKinematics, hal::kNumLegs> legs_{};
  EkfTickInfo info_;
  EkfCounters counters_;
};

}  // namespace stride::estimation
