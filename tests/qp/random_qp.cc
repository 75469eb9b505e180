#include "random_qp.h"

#include <limits>

namespace stride::qp::testing {
namespace {

Eigen::MatrixXd Gaussian(std::mt19937& rng, int rows, int cols) {
  std::normal_distribution<double> normal(0.0, 1.0);
  Eigen::MatrixXd m(rows, cols);
  for (int c = 0; c < cols; ++c) {
    for (int r = 0; r < rows; ++r) m(r, c) = normal(rng);
  }
  return m;
}

}  // namespace

QpData RandomFeasibleQp(std::mt19937& rng, int n, int n_eq, int n_in, const RandomQpOptions& options) {
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  QpData qp;
  const Eigen::MatrixXd M = Gaussian(rng, n, n);
  const double alpha = 0.01 + 0.99 * uniform(rng);
  qp.H = M * M.transpose() / n + alpha * Eigen::MatrixXd::Identity(n, n);
  qp.H = 0.5 * (qp.H + qp.H.transpose()).eval();
  qp.g = options.gradient_scale * Gaussian(rng, n, 1);
  const Eigen::VectorXd x_f = Gaussian(rng, n, 1);
  qp.A_eq = Gaussian(rng, n_eq, n);
  qp.b_eq = qp.A_eq * x_f;
  qp.A_in = Gaussian(rng, n_in, n);
  qp.b_in = qp.A_in * x_f;
  for (int j = 0; j < n_in; ++j) {
    if (uniform(rng) >= options.tight_fraction) qp.b_in(j) -= uniform(rng);
  }
  if (options.bounds) {
    constexpr double kInf = std::numeric_limits<double>::infinity();
    qp.lb.resize(n);
    qp.ub.resize(n);
    for (int i = 0; i < n; ++i) {
      qp.lb(i) = uniform(rng) < 0.2 ? -kInf : x_f(i) - 0.1 - 1.5 * uniform(rng);
      qp.ub(i) = uniform(rng) < 0.2 ? kInf : x_f(i) + 0.1 + 1.5 * uniform(rng);
    }
  }
  return qp;
}

}  // namespace stride::qp::testing
