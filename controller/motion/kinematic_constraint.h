// Hip-to-foot kinematic constraint (thesis eq 4.22-4.31, Appendix A).
//
// With the CoM at p_plane_com, orientation R_plane_base = Rz(yaw) Ry(pitch) Rx(roll)
// (eq 4.24) and the CoM-to-hip offset r_com_hip (base frame),
//   p_plane_hip = p_plane_com + R_plane_base r_com_hip            (eq 4.23)
//   h_kin = |p_plane_hip - p_plane_foot|^2                          (eq 4.22, eq 4.25)
// and the constraint is d_min^2 <= h_kin <= d_max^2. The gradient with respect to
// zeta = (x, y, z, yaw, pitch, roll) is eq 4.31:
//   dh/dp   = 2 (R r_com_hip - r_com_foot)
//   dh/dPhi = -2 r_com_foot' dR/dPhi r_com_hip, dR/dyaw = S(e_z) Rz Ry Rx,
//             dR/dpitch = Rz S(e_y) Ry Rx, dR/droll = Rz Ry S(e_x) Rx       (A.3-A.5)
// with r_com_foot = p_plane_foot - p_plane_com. (Appendix A writes the rotation with the
// opposite sign convention; these formulas are for the active rotation used here and
// are checked against finite differences in tests/motion.)
// All functions are real-time safe.
#pragma once

#include <Eigen/Core>

#include "motion/quintic_spline.h"

namespace stride::motion {

// R_plane_base = Rz(yaw) Ry(pitch) Rx(roll).
Eigen::Matrix3d RotationZyx(double yaw, double pitch, double roll);

// dR/d(yaw, pitch, roll) (eq A.4 in the active convention).
void RotationZyxDerivatives(double yaw, double pitch, double roll, Eigen::Matrix3d dR[3]);

// Second derivatives d2R/dPhi_i dPhi_j, i, j in {yaw, pitch, roll}.
void RotationZyxSecondDerivatives(double yaw, double pitch, double roll, Eigen::Matrix3d d2R[3][3]);

// h_kin of eq 4.25 at pose zeta (6-vector) and, if non-null, its gradient (eq 4.31)
// and Hessian with respect to zeta.
double HipFootDistanceSquared(const Vector6d& zeta, const Eigen::Vector3d& r_com_hip,
                              const Eigen::Vector3d& p_plane_foot, Vector6d* gradient, Matrix6d* hessian = nullptr);

}  // namespace stride::motion
