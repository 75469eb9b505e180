#include "motion/quintic_spline.h"

#include <Eigen/Dense>

namespace stride::motion {
namespace {

// Hermite basis polynomials in s = t/T, coefficients of s^0..s^5; velocity entries are
// scaled by T and acceleration entries by T^2 (applied in EvaluateBasis).
constexpr double kHermite[6][6] = {
    {1, 0, 0, -10, 15, -6},        // p0
    {0, 1, 0, -6, 8, -3},          // v0 (times T)
    {0, 0, 0.5, -1.5, 1.5, -0.5},  // a0 (times T^2)
    {0, 0, 0, 10, -15, 6},         // p1
    {0, 0, 0, -4, 7, -3},          // v1 (times T)
    {0, 0, 0, 0.5, -1, 0.5},       // a1 (times T^2)
};

}  // namespace

SplineBasis EvaluateBasis(double T, double t) {
  const double s = t / T;
  double p[6], dp[6], ddp[6];  // s^k and derivatives wrt s
  p[0] = 1.0;
  for (int k = 1; k < 6; ++k) p[k] = p[k - 1] * s;
  dp[0] = 0.0;
  ddp[0] = ddp[1] = 0.0;
  for (int k = 1; k < 6; ++k) dp[k] = k * p[k - 1];
  for (int k = 2; k < 6; ++k) ddp[k] = k * (k - 1) * p[k - 2];
  const double scale[6] = {1.0, T, T * T, 1.0, T, T * T};
  SplineBasis b;
  for (int i = 0; i < 6; ++i) {
    double v0 = 0, v1 = 0, v2 = 0;
    for (int k = 0; k < 6; ++k) {
      v0 += kHermite[i][k] * p[k];
      v1 += kHermite[i][k] * dp[k];
      v2 += kHermite[i][k] * ddp[k];
    }
    b.pos[i] = scale[i] * v0;
    b.vel[i] = scale[i] * v1 / T;
    b.acc[i] = scale[i] * v2 / (T * T);
  }
  return b;
}

Vector6d MonomialCoefficients(double T, const Vector6d& y) {
  const double scale[6] = {1.0, T, T * T, 1.0, T, T * T};
  Vector6d alpha = Vector6d::Zero();  // [a5 .. a0]
  for (int k = 0; k < 6; ++k) {
    double c = 0;  // coefficient of s^k
    for (int i = 0; i < 6; ++i) c += kHermite[i][k] * scale[i] * y[i];
    alpha[5 - k] = c / std::pow(T, k);
  }
  return alpha;
}

Vector6d Eta(double t, int derivative) {
  Vector6d e = Vector6d::Zero();
  for (int k = 0; k < 6; ++k) {  // entry 5 - k holds t^k
    if (k < derivative) continue;
    double c = 1.0;
    for (int j = 0; j < derivative; ++j) c *= (k - j);
    e[5 - k] = c * std::pow(t, k - derivative);
  }
  return e;
}

Matrix6d AccelerationHessianMonomial(double T) {
  // eq 4.9 written out: entries int_0^T (d^2 t^i)(d^2 t^j) dt for i, j in {5, 4, 3, 2}
  Matrix6d Q = Matrix6d::Zero();
  for (int a = 0; a < 4; ++a) {
    for (int b = 0; b < 4; ++b) {
      const int i = 5 - a, j = 5 - b;
      const double ci = i * (i - 1), cj = j * (j - 1);
      const int p = i + j - 3;
      Q(a, b) = ci * cj * std::pow(T, p) / p;
    }
  }
  return Q;
}

Matrix6d AccelerationHessianJunction(double T) {
  // 4-point Gauss-Legendre is exact for the degree-6 integrand
  static const double kNodes[4] = {-0.8611363115940526, -0.3399810435848563, 0.3399810435848563, 0.8611363115940526};
  static const double kWeights[4] = {0.3478548451374538, 0.6521451548625461, 0.6521451548625461, 0.3478548451374538};
  Matrix6d Q = Matrix6d::Zero();
  for (int q = 0; q < 4; ++q) {
    const double t = 0.5 * T * (kNodes[q] + 1.0);
    const Vector6d a = EvaluateBasis(T, t).acc;
    Q.noalias() += (0.5 * T * kWeights[q]) * a * a.transpose();
  }
  return Q;
}

}  // namespace stride::motion
