#include "motion/zmp_constraint.h"

#include <algorithm>
#include <cmath>
#include <utility>

namespace stride::motion {
namespace {

double Cross(const Eigen::Vector2d& o, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  return (a.x() - o.x()) * (b.y() - o.y()) - (a.y() - o.y()) * (b.x() - o.x());
}

}  // namespace

SupportPolygon MakeSupportPolygon(const Eigen::Vector2d* feet, int num_feet, double margin, double line_half_width,
                                  double point_half_width) {
  SupportPolygon poly;
  auto add = [&](const Eigen::Vector2d& d, double r) {
    poly.edges[poly.num_edges].d = d;
    poly.edges[poly.num_edges].r = r;
    ++poly.num_edges;
  };
  if (num_feet == 0) return poly;
  // convex hull (monotone chain, counter-clockwise) of at most 4 points
  std::array<Eigen::Vector2d, 4> pts;
  for (int i = 0; i < num_feet; ++i) pts[i] = feet[i];
  for (int i = 1; i < num_feet; ++i) {  // insertion sort by (x, y)
    for (int j = i; j > 0; --j) {
      const Eigen::Vector2d& a = pts[j];
      const Eigen::Vector2d& b = pts[j - 1];
      if (!(a.x() < b.x() || (a.x() == b.x() && a.y() < b.y()))) break;
      std::swap(pts[j], pts[j - 1]);
    }
  }
  std::array<Eigen::Vector2d, 8> hull;
  int k = 0;
  for (int i = 0; i < num_feet; ++i) {
    while (k >= 2 && Cross(hull[k - 2], hull[k - 1], pts[i]) <= 1e-12) --k;
    hull[k++] = pts[i];
  }
  for (int i = num_feet - 2, t = k + 1; i >= 0; --i) {
    while (k >= t && Cross(hull[k - 2], hull[k - 1], pts[i]) <= 1e-12) --k;
    hull[k++] = pts[i];
  }
  const int n_hull = std::max(1, k - 1);
  if (n_hull >= 3) {
    for (int i = 0; i < n_hull; ++i) {
      const Eigen::Vector2d a = hull[i], b = hull[(i + 1) % n_hull];
      const Eigen::Vector2d e = (b - a).normalized();
      const Eigen::Vector2d d(-e.y(), e.x());  // inward normal of a CCW polygon
      add(d, -d.dot(a) - margin);
    }
  } else if (n_hull == 2 && (hull[1] - hull[0]).norm() > 1e-9) {
    const Eigen::Vector2d a = hull[0], b = hull[1];
    const Eigen::Vector2d e = (b - a).normalized();
    const Eigen::Vector2d nrm(-e.y(), e.x());
    add(nrm, -nrm.dot(a) + line_half_width);
    add(-nrm, nrm.dot(a) + line_half_width);
    add(e, -e.dot(a) - margin);
    add(-e, e.dot(b) - margin);
  } else {
    const Eigen::Vector2d a = hull[0];
    add(Eigen::Vector2d(1, 0), -a.x() + point_half_width);
    add(Eigen::Vector2d(-1, 0), a.x() + point_half_width);
    add(Eigen::Vector2d(0, 1), -a.y() + point_half_width);
    add(Eigen::Vector2d(0, -1), a.y() + point_half_width);
  }
  return poly;
}

double ZmpRow(const ZmpModel& model, const Edge& edge, const Vector6d& zeta, const Vector6d& zeta_ddot,
              Vector6d* d_zeta, Vector6d* d_zeta_ddot) {
  const double m = model.mass;
  const double x = zeta[0], y = zeta[1], z = zeta[2];
  const double ax = -zeta_ddot[0], ay = -zeta_ddot[1], az = -model.gravity - zeta_ddot[2];
  const double Mx = m * (y * az - z * ay) - model.inertia.x() * zeta_ddot[5];
  const double My = m * (z * ax - x * az) - model.inertia.y() * zeta_ddot[4];
  const double px = edge.d.x(), py = edge.d.y(), r = edge.r;
  const double s = 1.0 / (m * model.gravity);
  const double h = (px * My - py * Mx - r * m * az) * s;
  if (d_zeta != nullptr) {
    d_zeta->setZero();
    (*d_zeta)[0] = -px * m * az * s;
    (*d_zeta)[1] = -py * m * az * s;
    (*d_zeta)[2] = m * (px * ax + py * ay) * s;
  }
  if (d_zeta_ddot != nullptr) {
    d_zeta_ddot->setZero();
    (*d_zeta_ddot)[0] = -px * m * z * s;
    (*d_zeta_ddot)[1] = -py * m * z * s;
    (*d_zeta_ddot)[2] = m * (px * x + py * y + r) * s;
    (*d_zeta_ddot)[4] = -px * model.inertia.y() * s;
    (*d_zeta_ddot)[5] = py * model.inertia.x() * s;
  }
  return h;
}

Matrix6d ZmpCrossHessian(const ZmpModel& model, const Edge& edge) {
  // entry (i, j) = d2 h / (d zeta_i d zeta_ddot_j)
  const double s = 1.0 / model.gravity;  // m cancels
  const double px = edge.d.x(), py = edge.d.y();
  Matrix6d H = Matrix6d::Zero();
  H(0, 2) = px * s;  // d/dx of -px m az s, az = -g - zddot
  H(1, 2) = py * s;
  H(2, 0) = -px * s;  // d/dz of m (px ax + py ay) s, ax = -xddot
  H(2, 1) = -py * s;
  return H;
}

}  // namespace stride::motion
