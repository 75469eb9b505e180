// The model of the kinematic-inertial EKF (Bloesch et al. 2012, "State Estimation for
// Legged Robots - Consistent Fusion of Leg Kinematics and IMU"): its state, the IMU
// propagation, the foot measurement and their error-state Jacobians. Pure functions,
// so the filter (estimation/kinematic_inertial_ekf.h) and the finite-difference tests
// use the same code. Real-time safe: no allocation, no throw.
//
// Frames: W world (z up, gravity g_W from the robot model), I the IMU frame (the model's
// `imu` site, rigidly on the base). State x (nominal) and error dx (27):
//
//   r      W position of the IMU [m]                        dx[0:3]   r = r_hat + dr
//   v      W velocity of the IMU [m/s]                      dx[3:6]   v = v_hat + dv
//   q      R_W_I, unit quaternion                           dx[6:9]   R = R_hat Exp(dtheta)  (I frame)
//   b_f    accelerometer bias, I frame [m/s^2]              dx[9:12]
//   b_w    gyro bias, I frame [rad/s]                       dx[12:15]
//   p_i    W position of foot i's sphere centre [m], LF RF LH RH   dx[15+3i : 18+3i]
//
// Propagation over dt with the IMU sample u = (f~ specific force, w~ rate), both I frame,
// a = f~ - b_f, w = w~ - b_w (forward Euler, the sample held over the interval):
//
//   r' = r + v dt + (R a + g) dt^2 / 2
//   v' = v + (R a + g) dt                                                          (P1)
//   R' = R Exp(w dt);   b', p_i' = b, p_i  (random walks)
//
// Error-state transition F = d dx' / d dx (exact for (P1) to first order in dx):
//
//   dr' = dr + dt dv - dt^2/2 R[a]x dtheta - dt^2/2 R db_f
//   dv' = dv - dt R[a]x dtheta - dt R db_f                                          (P2)
//   dtheta' = Exp(w dt)^T dtheta - Jr(w dt) dt db_w
//
// Jr the right Jacobian of SO(3). Process noise (white accelerometer / gyro noise of
// density sigma_f, sigma_w, bias random walks sigma_bf, sigma_bw, foot random walk
// sigma_p) enters through the same Jacobians:
//
//   Q_rr = dt^3/4 sigma_f^2 I, Q_rv = dt^2/2 sigma_f^2 I, Q_vv = dt sigma_f^2 I,
//   Q_thth = dt sigma_w^2 I, Q_bf = dt sigma_bf^2 I, Q_bw = dt sigma_bw^2 I,
//   Q_pp = dt sigma_p^2 I (stance feet)                                            (P3)
//
// Foot measurement (leg kinematics, I frame): s_i = R^T (p_i - r)                    (M1)
// measured as s~_i = R_I_B (fk_B,i(q~) - r_B_I). Jacobian H_i = d s_i / d dx:
//
//   ds_i/ddr = -R^T,  ds_i/ddtheta = [s_i]x,  ds_i/ddp_i = R^T                       (M2)
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>

#include "hal/robot_types.h"

namespace stride::estimation {

inline constexpr int kEkfErrorDim = 15 + 3 * hal::kNumLegs;  // 27
inline constexpr int kIdxR = 0, kIdxV = 3, kIdxTheta = 6, kIdxBf = 9, kIdxBw = 12, kIdxFeet = 15;
inline constexpr int FootIndex(int leg) { return kIdxFeet + 3 * leg; }

using EkfVector = Eigen::Matrix<double, kEkfErrorDim, 1>;
using EkfMatrix = Eigen::Matrix<double, kEkfErrorDim, kEkfErrorDim>;
using EkfMeasurementJacobian = Eigen::Matrix<double, 3, kEkfErrorDim>;

struct EkfState {
  Eigen::Vector3d r_world_imu = Eigen::Vector3d::Zero();
  Eigen::Vector3d v_world_imu = Eigen::Vector3d::Zero();
  Eigen::Quaterniond q_world_imu = Eigen::Quaterniond::Identity();
  Eigen::Vector3d b_accel_imu = Eigen::Vector3d::Zero();
  Eigen::Vector3d b_gyro_imu = Eigen::Vector3d::Zero();
  std::array<Eigen::Vector3d, hal::kNumLegs> p_world_foot{};
};

struct ImuSample {
  Eigen::Vector3d gyro_imu = Eigen::Vector3d::Zero();   // rad/s, I frame
  Eigen::Vector3d accel_imu = Eigen::Vector3d::Zero();  // m/s^2 specific force, I frame
};

struct EkfNoise {
  double accel_density = 0.0;    // sigma_f [m/s^2/sqrt(Hz)]
  double gyro_density = 0.0;     // sigma_w [rad/s/sqrt(Hz)]
  double accel_bias_walk = 0.0;  // sigma_bf [m/s^3/sqrt(Hz)]
  double gyro_bias_walk = 0.0;   // sigma_bw [rad/s^2/sqrt(Hz)]
  double foot_walk = 0.0;        // sigma_p [m/sqrt(s)], stance feet
};

// [v]x, so that [a]x b = a x b.
inline Eigen::Matrix3d Skew(const Eigen::Vector3d& v) {
  Eigen::Matrix3d m;
  m << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
  return m;
}

// Exp of so(3) as a unit quaternion (exact; first order below 1e-12 rad).
Eigen::Quaterniond ExpQuat(const Eigen::Vector3d& phi);
// Log of a unit quaternion: the rotation vector in (-pi, pi].
Eigen::Vector3d LogQuat(const Eigen::Quaterniond& q);
// Right Jacobian of SO(3): Exp(phi + d) = Exp(phi) Exp(Jr(phi) d) to first order.
Eigen::Matrix3d RightJacobian(const Eigen::Vector3d& phi);

// (P1): x propagated over dt [s] with the IMU sample u and gravity g_world [m/s^2].
void PropagateState(const EkfState& x, const ImuSample& u, const Eigen::Vector3d& g_world, double dt, EkfState& out);
// (P2): the error-state transition of PropagateState at x.
void ProcessJacobian(const EkfState& x, const ImuSample& u, double dt, EkfMatrix& F);
// (P3): the discrete process noise; feet with stance[i] false get none (their block is
// reset by the filter).
void ProcessNoise(const EkfNoise& noise, double dt, const std::array<bool, hal::kNumLegs>& stance, EkfMatrix& Q);

// (M1): the foot position relative to the IMU in the I frame predicted by x.
Eigen::Vector3d PredictFootMeasurement(const EkfState& x, int leg);
// (M2).
void FootMeasurementJacobian(const EkfState& x, int leg, EkfMeasurementJacobian& H);

// x [+] dx (the error definitions above) and its inverse a [-] b = dx with b [+] dx = a.
EkfState BoxPlus(const EkfState& x, const EkfVector& dx);
EkfVector BoxMinus(const EkfState& a, const EkfState& b);

}  // namespace stride::estimation
