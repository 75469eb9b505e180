#include "qp/dense_qp.h"

#include <stdexcept>

namespace stride::qp {

const char* ToString(QpStatus status) {
  switch (status) {
    case QpStatus::kOptimal: return "optimal";
    case QpStatus::kInfeasible: return "infeasible";
    case QpStatus::kNonConvex: return "non-convex";
    case QpStatus::kIterationLimit: return "iteration-limit";
    case QpStatus::kInvalidInput: return "invalid-input";
  }
  return "unknown";
}

// Placeholder bodies so dependants can link while the solver lands.
void DenseQpSolver::Configure(int n, int n_eq, int n_ineq, const QpSettings& settings) {
  if (n < 1 || n_eq < 0 || n_ineq < 0) throw std::invalid_argument("DenseQpSolver::Configure: bad sizes");
  n_ = n; n_eq_ = n_eq; n_ineq_ = n_ineq; settings_ = settings;
}
bool DenseQpSolver::FactorizeHessian(const Eigen::MatrixXd&) { return false; }
QpStatus DenseQpSolver::Solve(const Eigen::VectorXd&, Eigen::Ref<const Eigen::MatrixXd>,
                              Eigen::Ref<const Eigen::VectorXd>, Eigen::Ref<const Eigen::MatrixXd>,
                              Eigen::Ref<const Eigen::VectorXd>, Eigen::VectorXd&) {
  return status_ = QpStatus::kInvalidInput;
}
QpStatus DenseQpSolver::Solve(const Eigen::VectorXd&, Eigen::Ref<const Eigen::MatrixXd>,
                              Eigen::Ref<const Eigen::VectorXd>, Eigen::Ref<const Eigen::MatrixXd>,
                              Eigen::Ref<const Eigen::VectorXd>, Eigen::Ref<const Eigen::VectorXd>,
                              Eigen::Ref<const Eigen::VectorXd>, Eigen::VectorXd&) {
  return status_ = QpStatus::kInvalidInput;
}
QpStatus DenseQpSolver::Solve(const Eigen::MatrixXd&, const Eigen::VectorXd&,
                              Eigen::Ref<const Eigen::MatrixXd>, Eigen::Ref<const Eigen::VectorXd>,
                              Eigen::Ref<const Eigen::MatrixXd>, Eigen::Ref<const Eigen::VectorXd>,
                              Eigen::VectorXd&) {
  return status_ = QpStatus::kInvalidInput;
}
void DenseQpSolver::SetWarmStart(std::span<const int>) {}
void DenseQpSolver::ClearWarmStart() {}

}  // namespace stride::qp
