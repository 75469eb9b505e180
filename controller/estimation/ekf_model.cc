#include "estimation/ekf_model.h"

#include <cmath>

namespace stride::estimation {

Eigen::Quaterniond ExpQuat(const Eigen::Vector3d& phi) {
  const double angle = phi.norm();
  if (angle < 1e-12) return Eigen::Quaterniond(1.0, 0.5 * phi.x(), 0.5 * phi.y(), 0.5 * phi.z()).normalized();
  return Eigen::Quaterniond(Eigen::AngleAxisd(angle, phi / angle));
}

Eigen::Vector3d LogQuat(const Eigen::Quaterniond& q_in) {
  // the shorter of the two equal rotations (w >= 0)
  const Eigen::Quaterniond q = q_in.w() < 0 ? Eigen::Quaterniond(-q_in.coeffs()) : q_in;
  const double s = q.vec().norm();
  if (s < 1e-12) return 2.0 * q.vec();
  return 2.0 * std::atan2(s, q.w()) / s * q.vec();
}

Eigen::Matrix3d RightJacobian(const Eigen::Vector3d& phi) {
  const double a = phi.norm();
  const Eigen::Matrix3d k = Skew(phi);
  if (a < 1e-6) return Eigen::Matrix3d::Identity() - 0.5 * k + k * k / 6.0;
  return Eigen::Matrix3d::Identity() - (1.0 - std::cos(a)) / (a * a) * k + (a - std::sin(a)) / (a * a * a) * k * k;
}

void PropagateState(const EkfState& x, const ImuSample& u, const Eigen::Vector3d& g_world, double dt, EkfState& out) {
  const Eigen::Vector3d a = u.accel_imu - x.b_accel_imu;
  const Eigen::Vector3d w = u.gyro_imu - x.b_gyro_imu;
  const Eigen::Vector3d acc_world = x.q_world_imu * a + g_world;
  out = x;
  out.r_world_imu = x.r_world_imu + dt * x.v_world_imu + 0.5 * dt * dt * acc_world;
  out.v_world_imu = x.v_world_imu + dt * acc_world;
  out.q_world_imu = (x.q_world_imu * ExpQuat(dt * w)).normalized();
}

void ProcessJacobian(const EkfState& x, const ImuSample& u, double dt, EkfMatrix& F) {
  const Eigen::Vector3d a = u.accel_imu - x.b_accel_imu;
  const Eigen::Vector3d w = u.gyro_imu - x.b_gyro_imu;
  const Eigen::Matrix3d R = x.q_world_imu.toRotationMatrix();
  const Eigen::Matrix3d R_skew_a = R * Skew(a);
  F.setIdentity();
  F.block<3, 3>(kIdxR, kIdxV) = dt * Eigen::Matrix3d::Identity();
  F.block<3, 3>(kIdxR, kIdxTheta) = -0.5 * dt * dt * R_skew_a;
  F.block<3, 3>(kIdxR, kIdxBf) = -0.5 * dt * dt * R;
  F.block<3, 3>(kIdxV, kIdxTheta) = -dt * R_skew_a;
  F.block<3, 3>(kIdxV, kIdxBf) = -dt * R;
  F.block<3, 3>(kIdxTheta, kIdxTheta) = ExpQuat(dt * w).toRotationMatrix().transpose();
  F.block<3, 3>(kIdxTheta, kIdxBw) = -dt * RightJacobian(dt * w);
}

void ProcessNoise(const EkfNoise& n, double dt, const std::array<bool, hal::kNumLegs>& stance, EkfMatrix& Q) {
  const Eigen::Matrix3d I = Eigen::Matrix3d::Identity();
  const double f2 = n.accel_density * n.accel_density;
  Q.setZero();
  Q.block<3, 3>(kIdxR, kIdxR) = 0.25 * dt * dt * dt * f2 * I;
  Q.block<3, 3>(kIdxR, kIdxV) = 0.5 * dt * dt * f2 * I;
  Q.block<3, 3>(kIdxV, kIdxR) = 0.5 * dt * dt * f2 * I;
  Q.block<3, 3>(kIdxV, kIdxV) = dt * f2 * I;
  Q.block<3, 3>(kIdxTheta, kIdxTheta) = dt * n.gyro_density * n.gyro_density * I;
  Q.block<3, 3>(kIdxBf, kIdxBf) = dt * n.accel_bias_walk * n.accel_bias_walk * I;
  Q.block<3, 3>(kIdxBw, kIdxBw) = dt * n.gyro_bias_walk * n.gyro_bias_walk * I;
  for (int leg = 0; leg < hal::kNumLegs; ++leg) {
    if (stance[leg]) Q.block<3, 3>(FootIndex(leg), FootIndex(leg)) = dt * n.foot_walk * n.foot_walk * I;
  }
}

Eigen::Vector3d PredictFootMeasurement(const EkfState& x, int leg) {
  return x.q_world_imu.conjugate() * (x.p_world_foot[leg] - x.r_world_imu);
}

void FootMeasurementJacobian(const EkfState& x, int leg, EkfMeasurementJacobian& H) {
  const Eigen::Matrix3d Rt = x.q_world_imu.toRotationMatrix().transpose();
  H.setZero();
  H.block<3, 3>(0, kIdxR) = -Rt;
  H.block<3, 3>(0, kIdxTheta) = Skew(PredictFootMeasurement(x, leg));
  H.block<3, 3>(0, FootIndex(leg)) = Rt;
}

EkfState BoxPlus(const EkfState& x, const EkfVector& dx) {
  EkfState out = x;
  out.r_world_imu += dx.segment<3>(kIdxR);
  out.v_world_imu += dx.segment<3>(kIdxV);
  out.q_world_imu = (x.q_world_imu * ExpQuat(dx.segment<3>(kIdxTheta))).normalized();
  out.b_accel_imu += dx.segment<3>(kIdxBf);
  out.b_gyro_imu += dx.segment<3>(kIdxBw);
  for (int leg = 0; leg < hal::kNumLegs; ++leg) out.p_world_foot[leg] += dx.segment<3>(FootIndex(leg));
  return out;
}

EkfVector BoxMinus(const EkfState& a, const EkfState& b) {
  EkfVector dx;
  dx.segment<3>(kIdxR) = a.r_world_imu - b.r_world_imu;
  dx.segment<3>(kIdxV) = a.v_world_imu - b.v_world_imu;
  dx.segment<3>(kIdxTheta) = LogQuat(b.q_world_imu.conjugate() * a.q_world_imu);
  dx.segment<3>(kIdxBf) = a.b_accel_imu - b.b_accel_imu;
  dx.segment<3>(kIdxBw) = a.b_gyro_imu - b.b_gyro_imu;
  for (int leg = 0; leg < hal::kNumLegs; ++leg) {
    dx.segment<3>(FootIndex(leg)) = a.p_world_foot[leg] - b.p_world_foot[leg];
  }
  return dx;
}

}  // namespace stride::estimation
