#include "motion/kinematic_constraint.h"

#include <Eigen/Dense>
#include <cmath>

namespace stride::motion {
namespace {

Eigen::Matrix3d Rx(double a) {
  const double c = std::cos(a), s = std::sin(a);
  Eigen::Matrix3d R;
  R << 1, 0, 0, 0, c, -s, 0, s, c;
  return R;
}
Eigen::Matrix3d Ry(double a) {
  const double c = std::cos(a), s = std::sin(a);
  Eigen::Matrix3d R;
  R << c, 0, s, 0, 1, 0, -s, 0, c;
  return R;
}
Eigen::Matrix3d Rz(double a) {
  const double c = std::cos(a), s = std::sin(a);
  Eigen::Matrix3d R;
  R << c, -s, 0, s, c, 0, 0, 0, 1;
  return R;
}
// S(e_k) of eq 4.30 / A.5 (active convention): S(e) v = e x v
Eigen::Matrix3d Skew(int axis) {
  Eigen::Vector3d e = Eigen::Vector3d::Zero();
  e[axis] = 1.0;
  Eigen::Matrix3d S;
  S << 0, -e.z(), e.y(), e.z(), 0, -e.x(), -e.y(), e.x(), 0;
  return S;
}

}  // namespace

Eigen::Matrix3d RotationZyx(double yaw, double pitch, double roll) { return Rz(yaw) * Ry(pitch) * Rx(roll); }

void RotationZyxDerivatives(double yaw, double pitch, double roll, Eigen::Matrix3d dR[3]) {
  const Eigen::Matrix3d z = Rz(yaw), y = Ry(pitch), x = Rx(roll);
  dR[0] = Skew(2) * z * y * x;
  dR[1] = z * Skew(1) * y * x;
  dR[2] = z * y * Skew(0) * x;
}

void RotationZyxSecondDerivatives(double yaw, double pitch, double roll, Eigen::Matrix3d d2R[3][3]) {
  // factor k (0: Rz, 1: Ry, 2: Rx) differentiated once is S_k R_k, twice S_k^2 R_k
  const Eigen::Matrix3d R[3] = {Rz(yaw), Ry(pitch), Rx(roll)};
  const Eigen::Matrix3d S[3] = {Skew(2), Skew(1), Skew(0)};
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) {
      Eigen::Matrix3d F[3] = {R[0], R[1], R[2]};
      F[i] = S[i] * F[i];
      F[j] = S[j] * F[j];
      d2R[i][j] = F[0] * F[1] * F[2];
    }
  }
}

double HipFootDistanceSquared(const Vector6d& zeta, const Eigen::Vector3d& r_com_hip,
                              const Eigen::Vector3d& p_plane_foot, Vector6d* gradient, Matrix6d* hessian) {
  const Eigen::Vector3d p_plane_com = zeta.head<3>();
  const Eigen::Matrix3d R = RotationZyx(zeta[3], zeta[4], zeta[5]);
  const Eigen::Vector3d r_com_foot = p_plane_foot - p_plane_com;
  const Eigen::Vector3d e = R * r_com_hip - r_com_foot;  // p_plane_hip - p_plane_foot
  const double h = e.squaredNorm();
  if (gradient == nullptr && hessian == nullptr) return h;
  Eigen::Matrix3d dR[3];
  RotationZyxDerivatives(zeta[3], zeta[4], zeta[5], dR);
  Eigen::Vector3d dRr[3];
  for (int i = 0; i < 3; ++i) dRr[i] = dR[i] * r_com_hip;
  if (gradient != nullptr) {
    // eq 4.31
    gradient->head<3>() = 2.0 * e;
    for (int i = 0; i < 3; ++i) (*gradient)[3 + i] = -2.0 * r_com_foot.dot(dRr[i]);
  }
  if (hessian != nullptr) {
    Eigen::Matrix3d d2R[3][3];
    RotationZyxSecondDerivatives(zeta[3], zeta[4], zeta[5], d2R);
    hessian->setZero();
    hessian->topLeftCorner<3, 3>() = 2.0 * Eigen::Matrix3d::Identity();
    for (int i = 0; i < 3; ++i) {
      hessian->block<3, 1>(0, 3 + i) = 2.0 * dRr[i];
      hessian->block<1, 3>(3 + i, 0) = 2.0 * dRr[i].transpose();
      for (int j = 0; j < 3; ++j) {
        (*hessian)(3 + i, 3 + j) = 2.0 * (dRr[i].dot(dRr[j]) + e.dot(d2R[i][j] * r_com_hip));
      }
    }
  }
  return h;
}

}  // namespace stride::motion
