// Quintic splines (thesis eq 4.3-4.6) parameterised by junction states.
//
// On a spline of duration T each DoF is the unique quintic with given position,
// velocity and acceleration at both ends, y = (p0, v0, a0, p1, v1, a1):
//   xi(t) = sum_i b_i(t) y_i,  xi_dot(t) = sum_i b'_i(t) y_i,  xi_ddot(t) = sum_i b''_i(t) y_i.
// Adjacent splines share the junction state, so position, velocity and acceleration are
// continuous by construction: the junction equalities of eq 4.15 hold identically and
// the variables are about halved. Conversion to the monomial coefficients alpha of
// eq 4.4 ([a5 a4 a3 a2 a1 a0], local time t in [0, T]) is provided for output and tests.
// All functions are real-time safe (no allocation).
#pragma once

#include <Eigen/Core>

namespace stride::motion {

using Vector6d = Eigen::Matrix<double, 6, 1>;
using Matrix6d = Eigen::Matrix<double, 6, 6>;

struct SplineBasis {
  Vector6d pos;  // b_i(t)
  Vector6d vel;  // b'_i(t)
  Vector6d acc;  // b''_i(t)
};

// Basis weights at local time t in [0, T] of a spline of duration T > 0.
SplineBasis EvaluateBasis(double T, double t);

// Monomial coefficients alpha = [a5 a4 a3 a2 a1 a0] (eq 4.4) of the quintic with end
// states y on [0, T].
Vector6d MonomialCoefficients(double T, const Vector6d& y);

// eta(t) = [t^5 t^4 t^3 t^2 t 1] and its first two derivatives (eq 4.4, eq 4.6).
Vector6d Eta(double t, int derivative);

// Hessian of the acceleration cost int_0^T xi_ddot^2 dt in the monomial coefficients
// (eq 4.9; 1/2 alpha' Q alpha would be half of it: this returns Q with
// alpha' Q alpha = int xi_ddot^2 dt).
Matrix6d AccelerationHessianMonomial(double T);

// Same cost in the junction states: y' Q y = int_0^T xi_ddot^2 dt.
Matrix6d AccelerationHessianJunction(double T);

}  // namespace stride::motion
