#include "estimation/kinematic_inertial_ekf.h"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "hal/state_bits.h"

namespace stride::estimation {
namespace {

bool AllFinite(const double* v, int n) {
  for (int i = 0; i < n; ++i) {
    if (!std::isfinite(v[i])) return false;
  }
  return true;
}

Eigen::Vector3d Vec(const std::array<double, 3>& a) { return {a[0], a[1], a[2]}; }

}  // namespace

void KinematicInertialEkf::Configure(const model::RobotModel& model, const EkfConfig& config) {
  Validate(config);
  model_ = &model;
  config_ = config;
  noise_ = {config.accel_noise_density, config.gyro_noise_density, config.accel_bias_random_walk,
            config.gyro_bias_random_walk, config.foot_random_walk};
  const mjModel* m = model.mj();
  g_world_ = Eigen::Map<const Eigen::Vector3d>(m->opt.gravity);
  // the IMU's mounting: the `imu` site on the base body, else the base origin and frame
  r_base_imu_.setZero();
  q_base_imu_.setIdentity();
  if (const int site = mj_name2id(m, mjOBJ_SITE, "imu"); site >= 0) {
    if (m->site_bodyid[site] != model.base_body()) {
      throw std::runtime_error("robot model: the 'imu' site is not on the base body");
    }
    r_base_imu_ = Eigen::Map<const Eigen::Vector3d>(m->site_pos + 3 * site);
    q_base_imu_ = Eigen::Quaterniond(m->site_quat[4 * site], m->site_quat[4 * site + 1], m->site_quat[4 * site + 2],
                                     m->site_quat[4 * site + 3])
                      .normalized();
  }
  for (int leg = 0; leg < hal::kNumLegs; ++leg) {
    const int geom = mj_name2id(m, mjOBJ_GEOM, (std::string(hal::kLegNames[leg]) + "_foot").c_str());
    foot_radius_[leg] = geom >= 0 && m->geom_type[geom] == mjGEOM_SPHERE ? m->geom_size[3 * geom] : 0.0;
  }
  data_ = std::make_unique<model::RobotData>(model);
  counters_ = {};
  Reset();
}

void KinematicInertialEkf::Reset() {
  initialized_ = false;
  have_initial_ = false;
  imu_repeats_ = 0;
  info_ = {};
}

void KinematicInertialEkf::Reset(const model::BaseState& initial) {
  Reset();
  initial_ = initial;
  have_initial_ = true;
}

void KinematicInertialEkf::Kinematics(const hal::RobotState& state) {
  // the legs in the base frame: the model with its base at the origin, unrotated
  model::Vector12 q;
  for (int j = 0; j < hal::kNumJoints; ++j) q[j] = state.q[j];
  model::SetState(*model_, *data_, model::BaseState{}, q, model::Vector12::Zero());
  const Eigen::Matrix3d R_imu_base = q_base_imu_.conjugate().toRotationMatrix();
  model::Matrix3x18 J;
  for (int leg = 0; leg < hal::kNumLegs; ++leg) {
    model::FootJacobian(*model_, *data_, leg, J);
    legs_[leg].s_imu_foot.noalias() = R_imu_base * (model::FootPosition(*model_, *data_, leg) - r_base_imu_);
    legs_[leg].jacobian.noalias() = R_imu_base * J.block<3, 3>(0, 6 + 3 * leg);
    // the foot's angular velocity relative to the base (base frame): the shank's rotational
    // Jacobian times the leg's joint rates
    Eigen::Matrix<double, 3, model::kNv, Eigen::RowMajor> jr;
    const int site = model_->foot_site(leg);
    mj_jac(model_->mj(), data_->mj(), nullptr, jr.data(), data_->mj()->site_xpos + 3 * site,
           model_->mj()->site_bodyid[site]);
    const Eigen::Vector3d qd_leg(state.qd[3 * leg], state.qd[3 * leg + 1], state.qd[3 * leg + 2]);
    legs_[leg].omega_base_foot = jr.block<3, 3>(0, 6 + 3 * leg) * qd_leg;
  }
}

void KinematicInertialEkf::ResetBlock(int index, double variance) {
  P_.middleRows<3>(index).setZero();
  P_.middleCols<3>(index).setZero();
  P_.block<3, 3>(index, index) = variance * Eigen::Matrix3d::Identity();
}

void KinematicInertialEkf::AnchorFoot(int leg) {
  x_.p_world_foot[leg] = x_.r_world_imu + x_.q_world_imu * legs_[leg].s_imu_foot;
  ResetBlock(FootIndex(leg), config_.touchdown_foot_std_m * config_.touchdown_foot_std_m);
  rejected_in_row_[leg] = 0;
}

Eigen::Quaterniond KinematicInertialEkf::InitialAttitude(const hal::ImuReading& imu) const {
  Eigen::Quaterniond q(imu.quat_world_imu[0], imu.quat_world_imu[1], imu.quat_world_imu[2], imu.quat_world_imu[3]);
  if (q.norm() > 0.5) return q.normalized();
  // no attitude output (hal: all zeros): roll and pitch from gravity, yaw 0; at rest the
  // accelerometer reads -g in the IMU frame, i.e. it points along world +z
  const Eigen::Vector3d f = Vec(imu.accel_imu);
  if (!(f.norm() > 0.5 * g_world_.norm())) return Eigen::Quaterniond::Identity();
  const Eigen::Quaterniond tilt = Eigen::Quaterniond::FromTwoVectors(f, -g_world_);
  // FromTwoVectors adds the smallest rotation, which may carry a yaw: take it out
  const Eigen::Matrix3d R = tilt.toRotationMatrix();
  const double yaw = std::atan2(R(1, 0), R(0, 0));
  return (Eigen::AngleAxisd(-yaw, Eigen::Vector3d::UnitZ()) * tilt).normalized();
}

void KinematicInertialEkf::Initialize(const hal::RobotState& state, const std::array<bool, hal::kNumLegs>& stance) {
  const hal::ImuReading& imu = state.imu;
  x_ = EkfState{};
  if (have_initial_) {
    const Eigen::Quaterniond q_world_base(initial_.quat_world_base[0], initial_.quat_world_base[1],
                                          initial_.quat_world_base[2], initial_.quat_world_base[3]);
    x_.q_world_imu = (q_world_base.normalized() * q_base_imu_).normalized();
    const Eigen::Vector3d w_imu = Vec(imu.gyro_imu);
    x_.r_world_imu = initial_.p_world_base + q_world_base.normalized() * r_base_imu_;
    x_.v_world_imu = initial_.v_world_base + x_.q_world_imu * w_imu.cross(q_base_imu_.conjugate() * r_base_imu_);
  } else {
    x_.q_world_imu = InitialAttitude(imu);
    // the height that puts the stance feet's sphere bottoms on z = 0; with no foot in
    // stance yet (the first tick, before the contact estimate has forces) the lowest
    // foot's: a robot that starts is standing on the ground, not 0.5 m under it
    double z = 0.0, z_lowest = -std::numeric_limits<double>::infinity();
    int n = 0;
    for (int leg = 0; leg < hal::kNumLegs; ++leg) {
      const double z_leg = foot_radius_[leg] - (x_.q_world_imu * legs_[leg].s_imu_foot).z();
      z_lowest = std::max(z_lowest, z_leg);
      if (!stance[leg]) continue;
      z += z_leg;
      ++n;
    }
    // the base origin over x = y = 0
    const Eigen::Vector3d c_world = x_.q_world_imu * (q_base_imu_.conjugate() * r_base_imu_);
    x_.r_world_imu = Eigen::Vector3d(c_world.x(), c_world.y(), n > 0 ? z / n : z_lowest);
  }
  const auto sq = [](double s) { return s * s; };
  P_.setZero();
  P_.block<3, 3>(kIdxR, kIdxR) = sq(config_.init_position_std_m) * Eigen::Matrix3d::Identity();
  P_.block<3, 3>(kIdxV, kIdxV) = sq(config_.init_velocity_std_mps) * Eigen::Matrix3d::Identity();
  P_.block<3, 3>(kIdxTheta, kIdxTheta) =
      Eigen::Vector3d(sq(config_.init_roll_pitch_std_rad), sq(config_.init_roll_pitch_std_rad),
                      sq(config_.init_yaw_std_rad))
          .asDiagonal();
  P_.block<3, 3>(kIdxBf, kIdxBf) = sq(config_.init_accel_bias_std) * Eigen::Matrix3d::Identity();
  P_.block<3, 3>(kIdxBw, kIdxBw) = sq(config_.init_gyro_bias_std) * Eigen::Matrix3d::Identity();
  for (int leg = 0; leg < hal::kNumLegs; ++leg) AnchorFoot(leg);
  initialized_ = true;
  ++counters_.initializations;
}

void KinematicInertialEkf::Predict(double dt, const std::array<bool, hal::kNumLegs>& stance, double accel_change) {
  ProcessJacobian(x_, imu_prev_, dt, F_);
  ProcessNoise(noise_, dt, stance, Q_);
  EkfState next;
  PropagateState(x_, imu_prev_, g_world_, dt, next);
  // rolling feet: a stance foot's sphere centre advances with its angular velocity,
  // v = w_foot x (r_f up) (rolling without slip on flat ground); w_foot = w_base + w_leg
  const Eigen::Vector3d up = -g_world_.normalized();
  const Eigen::Vector3d w_world_base = x_.q_world_imu * (imu_prev_.gyro_imu - x_.b_gyro_imu);
  const Eigen::Quaterniond q_world_base = x_.q_world_imu * q_base_imu_.conjugate();
  for (int leg = 0; leg < hal::kNumLegs; ++leg) {
    if (!config_.rolling_feet || !stance[leg] || foot_radius_[leg] <= 0.0) continue;
    const Eigen::Vector3d w_foot = w_world_base + q_world_base * legs_[leg].omega_base_foot;
    next.p_world_foot[leg] += dt * w_foot.cross(foot_radius_[leg] * up);
  }
  x_ = next;
  // P = F P F^T + Q; F differs from I only in its first 9 rows (r, v, theta), whose
  // entries lie in the first 15 columns (r, v, theta, biases)
  constexpr int kTop = 9, kCore = 15;
  const Eigen::Matrix<double, kTop, kCore> F_top = F_.topLeftCorner<kTop, kCore>();
  Eigen::Matrix<double, kTop, kEkfErrorDim> FP_top;
  FP_top.noalias() = F_top * P_.topRows<kCore>();
  P_.topRows<kTop>() = FP_top;
  Eigen::Matrix<double, kEkfErrorDim, kTop> PF_left;
  PF_left.noalias() = P_.leftCols<kCore>() * F_top.transpose();
  P_.leftCols<kTop>() = PF_left;
  P_ += Q_;
  // impacts: the held sample may carry a spike of one physics step (or miss one). The
  // change the white noise already explains is left out: the difference of two samples
  // has sqrt(2) sigma_f / sqrt(dt) per axis, its norm stays below 4x that at p = 0.999
  const double white = 4.0 * std::sqrt(2.0) * config_.accel_noise_density / std::sqrt(dt);
  const double sigma_v = config_.accel_change_noise_gain * dt * std::max(0.0, accel_change - white);
  P_.block<3, 3>(kIdxV, kIdxV).diagonal().array() += sigma_v * sigma_v;
}

double KinematicInertialEkf::Innovation(int leg, Eigen::Vector3d& y, Eigen::Matrix3d& S,
                                        EkfMeasurementJacobian& H) const {
  FootMeasurementJacobian(x_, leg, H);
  y = legs_[leg].s_imu_foot - PredictFootMeasurement(x_, leg);
  const double sq = config_.encoder_noise_rad * config_.encoder_noise_rad;
  const Eigen::Matrix3d& J = legs_[leg].jacobian;
  Eigen::Matrix3d R;
  R.noalias() = sq * J * J.transpose();
  R.diagonal().array() += config_.kinematics_noise_m * config_.kinematics_noise_m;
  // H has three 3 x 3 blocks (r, theta, foot): H P H^T from the matching blocks of P
  Eigen::Matrix<double, kEkfErrorDim, 3> PHt;
  PHt.noalias() = P_.middleCols<3>(kIdxR) * H.block<3, 3>(0, kIdxR).transpose();
  PHt.noalias() += P_.middleCols<3>(kIdxTheta) * H.block<3, 3>(0, kIdxTheta).transpose();
  PHt.noalias() += P_.middleCols<3>(FootIndex(leg)) * H.block<3, 3>(0, FootIndex(leg)).transpose();
  S.noalias() = H.block<3, 3>(0, kIdxR) * PHt.middleRows<3>(kIdxR);
  S.noalias() += H.block<3, 3>(0, kIdxTheta) * PHt.middleRows<3>(kIdxTheta);
  S.noalias() += H.block<3, 3>(0, FootIndex(leg)) * PHt.middleRows<3>(FootIndex(leg));
  S += R;
  const Eigen::LLT<Eigen::Matrix3d> llt(S);
  if (llt.info() != Eigen::Success) return std::numeric_limits<double>::infinity();
  return y.dot(llt.solve(y));
}

void KinematicInertialEkf::FuseFoot(int leg) {
  Eigen::Vector3d y;
  Eigen::Matrix3d S;
  EkfMeasurementJacobian H;
  if (!std::isfinite(Innovation(leg, y, S, H))) return;
  Eigen::Matrix<double, kEkfErrorDim, 3> PHt;
  PHt.noalias() = P_.middleCols<3>(kIdxR) * H.block<3, 3>(0, kIdxR).transpose();
  PHt.noalias() += P_.middleCols<3>(kIdxTheta) * H.block<3, 3>(0, kIdxTheta).transpose();
  PHt.noalias() += P_.middleCols<3>(FootIndex(leg)) * H.block<3, 3>(0, FootIndex(leg)).transpose();
  const Eigen::LLT<Eigen::Matrix3d> llt(S);
  // K = P H^T S^-1 (S symmetric: K^T = S^-1 (P H^T)^T)
  const Eigen::Matrix<double, 3, kEkfErrorDim> Kt = llt.solve(PHt.transpose());
  const EkfVector dx = Kt.transpose() * y;
  P_.noalias() -= PHt * Kt;  // P - K S K^T = P - P H^T S^-1 H P
  P_ = 0.5 * (P_ + P_.transpose()).eval();
  x_ = BoxPlus(x_, dx);
}

bool KinematicInertialEkf::ImuRepeated(const hal::ImuReading& imu) const {
  // bit for bit: a hung sensor repeats its words (0.0 and -0.0 differ)
  return hal::SameBits(imu, imu_raw_prev_);
}

void KinematicInertialEkf::WriteBase(model::BaseState& base) const {
  const Eigen::Quaterniond q_world_base = (x_.q_world_imu * q_base_imu_.conjugate()).normalized();
  const Eigen::Vector3d w_imu = imu_prev_.gyro_imu - x_.b_gyro_imu;
  const Eigen::Vector3d c_imu = q_base_imu_.conjugate() * r_base_imu_;  // base -> IMU in the I frame
  base.p_world_base = x_.r_world_imu - q_world_base * r_base_imu_;
  base.v_world_base = x_.v_world_imu - x_.q_world_imu * w_imu.cross(c_imu);
  base.quat_world_base = Eigen::Vector4d(q_world_base.w(), q_world_base.x(), q_world_base.y(), q_world_base.z());
  base.omega_base = q_base_imu_ * w_imu;
}

void KinematicInertialEkf::BaseCovarianceOf(BaseCovariance& out) const {
  // base quantities as functions of dx: p_b = r - R c, v_b = v - R (w x c), theta_b = R_B_I theta
  const Eigen::Matrix3d R = x_.q_world_imu.toRotationMatrix();
  const Eigen::Vector3d c = q_base_imu_.conjugate() * r_base_imu_;
  const Eigen::Vector3d w = imu_prev_.gyro_imu - x_.b_gyro_imu;
  Eigen::Matrix<double, 3, kEkfErrorDim> J = Eigen::Matrix<double, 3, kEkfErrorDim>::Zero();
  J.block<3, 3>(0, kIdxR).setIdentity();
  J.block<3, 3>(0, kIdxTheta) = R * Skew(c);
  out.p_world_base = J * P_ * J.transpose();
  J.setZero();
  J.block<3, 3>(0, kIdxV).setIdentity();
  J.block<3, 3>(0, kIdxTheta) = R * Skew(w.cross(c));
  J.block<3, 3>(0, kIdxBw) = -R * Skew(c);
  out.v_world_base = J * P_ * J.transpose();
  const Eigen::Matrix3d R_base_imu = q_base_imu_.toRotationMatrix();
  out.theta_base = R_base_imu * P_.block<3, 3>(kIdxTheta, kIdxTheta) * R_base_imu.transpose();
}

EstimateStatus KinematicInertialEkf::Update(const hal::RobotState& state, const std::array<bool, hal::kNumLegs>& stance,
                                            model::BaseState& base) {
  if (!model_) return EstimateStatus::kUnavailable;
  // 1. checks
  const hal::ImuReading& imu = state.imu;
  if (!AllFinite(imu.quat_world_imu.data(), 4) || !AllFinite(imu.gyro_imu.data(), 3) ||
      !AllFinite(imu.accel_imu.data(), 3)) {
    ++counters_.imu_invalid;
    return EstimateStatus::kImuInvalid;
  }
  if (!AllFinite(state.q.data(), hal::kNumJoints)) {
    ++counters_.invalid_joints;
    return EstimateStatus::kInvalidJoints;
  }
  imu_repeats_ = initialized_ && ImuRepeated(imu) ? imu_repeats_ + 1 : 0;
  imu_raw_prev_ = imu;
  if (imu_repeats_ + 1 >= config_.imu_stale_ticks) {
    ++counters_.imu_stale;
    return EstimateStatus::kImuStale;
  }
  const ImuSample sample{Vec(imu.gyro_imu), Vec(imu.accel_imu)};
  Kinematics(state);
  info_.stance = stance;
  info_.accepted = {};
  info_.mahalanobis2 = {};
  if (!initialized_) {
    Initialize(state, stance);
    imu_prev_ = sample;
    have_accel_before_prev_ = false;
    stamp_prev_ns_ = state.stamp_ns;
    stance_prev_ = stance;
    info_.all_rejected_s = 0.0;
    WriteBase(base);
    return EstimateStatus::kOk;
  }
  const double dt = static_cast<double>(state.stamp_ns - stamp_prev_ns_) * 1e-9;
  if (!(dt > 0.0)) {
    ++counters_.bad_timesteps;
    return EstimateStatus::kBadTimestep;
  }
  if (dt > config_.max_dt_s) {
    // nothing known about the gap: keep the pose, forget velocity and biases' certainty
    ++counters_.bad_timesteps;
    ResetBlock(kIdxV, config_.init_velocity_std_mps * config_.init_velocity_std_mps);
    imu_prev_ = sample;
    have_accel_before_prev_ = false;
    stamp_prev_ns_ = state.stamp_ns;
    return EstimateStatus::kBadTimestep;
  }
  ++counters_.updates;

  // 2. prediction with the held sample imu_prev_; how much it differs from its neighbours
  // (the sample before and this tick's) bounds the error of holding it over dt
  double accel_change = (sample.accel_imu - imu_prev_.accel_imu).norm();
  if (have_accel_before_prev_) accel_change = std::max(accel_change, (imu_prev_.accel_imu - accel_before_prev_).norm());
  Predict(dt, stance_prev_, accel_change);

  // 3. contact changes
  std::array<bool, hal::kNumLegs> touched_down{};
  for (int leg = 0; leg < hal::kNumLegs; ++leg) {
    if (stance[leg] && !stance_prev_[leg]) {
      AnchorFoot(leg);
      touched_down[leg] = true;
      ++counters_.touchdowns[leg];
    } else if (!stance[leg] && stance_prev_[leg]) {
      ResetBlock(FootIndex(leg), config_.touchdown_foot_std_m * config_.touchdown_foot_std_m);
    }
  }

  // 4. gate every stance foot against the prediction
  std::array<bool, hal::kNumLegs> gated_ok{};
  int measured = 0, accepted = 0;
  for (int leg = 0; leg < hal::kNumLegs; ++leg) {
    if (!stance[leg] || touched_down[leg]) continue;
    Eigen::Vector3d y;
    Eigen::Matrix3d S;
    EkfMeasurementJacobian H;
    const double d2 = Innovation(leg, y, S, H);
    info_.mahalanobis2[leg] = d2;
    gated_ok[leg] = d2 <= config_.innovation_gate_chi2;
    ++measured;
    accepted += gated_ok[leg];
  }
  for (int leg = 0; leg < hal::kNumLegs; ++leg) {
    if (!stance[leg] || touched_down[leg] || gated_ok[leg]) {
      rejected_in_row_[leg] = 0;
      continue;
    }
    ++counters_.gate_rejections[leg];
    // the other feet agree with the filter: this one slipped
    if (accepted > 0 && ++rejected_in_row_[leg] >= config_.slip_reanchor_ticks) {
      AnchorFoot(leg);
      touched_down[leg] = true;
      ++counters_.slip_reanchors[leg];
    }
  }

  // 5. update
  for (int leg = 0; leg < hal::kNumLegs; ++leg) {
    if (!gated_ok[leg] && !touched_down[leg]) continue;
    FuseFoot(leg);
    info_.accepted[leg] = true;
  }

  // 6. divergence: no foot agrees with the filter for a sustained time
  EstimateStatus status = EstimateStatus::kOk;
  if (measured > 0) info_.all_rejected_s = accepted == 0 ? info_.all_rejected_s + dt : 0.0;
  if (info_.all_rejected_s >= config_.divergence_time_s) {
    ++counters_.divergences;
    const auto sq = [](double s) { return s * s; };
    ResetBlock(kIdxV, sq(config_.init_velocity_std_mps));
    ResetBlock(kIdxBf, sq(config_.init_accel_bias_std));
    ResetBlock(kIdxBw, sq(config_.init_gyro_bias_std));
    for (int leg = 0; leg < hal::kNumLegs; ++leg) {
      if (stance[leg]) AnchorFoot(leg);
    }
    info_.all_rejected_s = 0.0;
    status = EstimateStatus::kDiverged;
  }

  accel_before_prev_ = imu_prev_.accel_imu;
  have_accel_before_prev_ = true;
  imu_prev_ = sample;
  stamp_prev_ns_ = state.stamp_ns;
  stance_prev_ = stance;
  WriteBase(base);
  return status;
}

}  // namespace stride::estimation
