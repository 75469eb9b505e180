#include "wbc/hierarchical_qp.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace stride::wbc {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

bool Ignored(double f) { return !(f < kInf); }  // +inf or NaN: row not imposed

}  // namespace

const char* ToString(HoLevelStatus status) {
  switch (status) {
    case HoLevelStatus::kSolved: return "solved";
    case HoLevelStatus::kSolvedWithSlack: return "solved_with_slack";
    case HoLevelStatus::kNoFreedom: return "no_freedom";
    case HoLevelStatus::kFailed: return "failed";
  }
  return "?";
}

void HierarchicalQp::Configure(int num_variables, std::span<const HoLevelLayout> levels, const HoSettings& settings) {
  if (num_variables < 1 || num_variables > kMaxHoVariables) {
    throw std::invalid_argument("HierarchicalQp: num_variables must be in [1, " + std::to_string(kMaxHoVariables) +
                                "]");
  }
  if (levels.empty()) throw std::invalid_argument("HierarchicalQp: no levels");
  if (!(settings.regularization > 0) || !(settings.relative_regularization >= 0) || !(settings.rank_tolerance > 0) ||
      !(settings.frozen_margin >= 0)) {
    throw std::invalid_argument("HierarchicalQp: regularization and rank_tolerance must be > 0");
  }
  n_ = num_variables;
  settings_ = settings;
  levels_.clear();
  levels_.resize(levels.size());
  int rows_so_far = 0;
  for (size_t p = 0; p < levels.size(); ++p) {
    const HoLevelLayout& layout = levels[p];
    if (layout.equality_rows < 0 || layout.equality_rows > kMaxHoEqualityRows || layout.inequality_rows < 0) {
      throw std::invalid_argument("HierarchicalQp: level " + std::to_string(p) + " has too many (or negative) rows");
    }
    Level& L = levels_[p];
    L.m = layout.equality_rows;
    L.k = layout.inequality_rows;
    L.first_row = rows_so_far;
    rows_so_far += L.k;
    L.A = Eigen::MatrixXd::Zero(L.m, n_);
    L.b = Eigen::VectorXd::Zero(L.m);
    L.D = Eigen::MatrixXd::Zero(L.k, n_);
    L.f = Eigen::VectorXd::Constant(L.k, kInf);
    L.v_star = Eigen::VectorXd::Zero(L.k);
    L.solver.Configure(n_, 0, rows_so_far, settings.qp);
    L.H = Eigen::MatrixXd::Zero(n_, n_);
    L.A_in = Eigen::MatrixXd::Zero(rows_so_far, n_);
    L.g = Eigen::VectorXd::Zero(n_);
    L.b_in = Eigen::VectorXd::Zero(rows_so_far);
    L.z = Eigen::VectorXd::Zero(n_);
    L.g_work = Eigen::VectorXd::Zero(n_);
    if (L.k > 0) {
      const int ns = n_ + L.k;
      L.slack_solver.Configure(ns, 0, rows_so_far, settings.qp);
      L.H_slack = Eigen::MatrixXd::Zero(ns, ns);
      L.A_in_slack = Eigen::MatrixXd::Zero(rows_so_far, ns);
      L.g_slack = Eigen::VectorXd::Zero(ns);
      L.z_slack = Eigen::VectorXd::Zero(ns);
      L.g_slack_work = Eigen::VectorXd::Zero(ns);
    }
  }
  x_ = Eigen::VectorXd::Zero(n_);
  Z_.setZero(n_, n_);
  Z_next_.setZero(n_, n_);
  free_.setOnes(n_);
  row_ = Eigen::VectorXd::Zero(n_);
}

void HierarchicalQp::SetFreeVariables(std::span<const char> free) {
  const int count = std::min<int>(static_cast<int>(free.size()), n_);
  for (int i = 0; i < count; ++i) free_[i] = free[i] ? 1 : 0;
}

double HierarchicalQp::Regularization(const Eigen::MatrixXd& H, int size) const {
  const double max_diag = H.diagonal().head(size).cwiseAbs().maxCoeff();
  return std::max(settings_.regularization, settings_.relative_regularization * max_diag);
}

bool HierarchicalQp::Solve() {
  // initial basis: unit vectors of the free variables
  x_.setZero();
  Z_.setZero(n_, n_);
  rank_ = 0;
  for (int i = 0; i < n_; ++i) {
    if (free_[i]) Z_(i, rank_++) = 1.0;
  }
  bool ok = true;
  for (int p = 0; p < num_levels(); ++p) {
    SolveLevel(p);
    ok = ok && levels_[p].report.status != HoLevelStatus::kFailed;
  }
  // residuals at the final solution (lower levels must not have changed them)
  for (Level& L : levels_) {
    if (L.m > 0) {
      residual_.head(L.m).noalias() = L.A * x_;
      residual_.head(L.m) -= L.b;
    }
    L.report.equality_residual = L.m > 0 ? residual_.head(L.m).norm() : 0.0;
    double violation = 0.0;
    for (int i = 0; i < L.k; ++i) {
      if (!Ignored(L.f[i])) violation = std::max(violation, L.D.row(i).dot(x_) - L.f[i]);
    }
    L.report.max_violation = violation;
  }
  return ok;
}

void HierarchicalQp::BuildInequalities(int p) {
  Level& L = levels_[p];
  for (int q = 0; q <= p; ++q) {
    const Level& Lq = levels_[q];
    if (Lq.k == 0) continue;
    // rows: -D_q Z z >= D_q x* - f_q (- v*_q - margin for frozen levels)
    // only the first rank_ columns of Z are in use; the rest of the block stays zero
    auto rows = L.A_in.middleRows(Lq.first_row, Lq.k);
    rows.leftCols(rank_).noalias() = Lq.D * Z_.leftCols(rank_);
    rows.leftCols(rank_) *= -1.0;
    rows.rightCols(n_ - rank_).setZero();
    for (int i = 0; i < Lq.k; ++i) {
      double& rhs = L.b_in[Lq.first_row + i];
      if (Ignored(Lq.f[i])) {
        rhs = -kInf;
        continue;
      }
      rhs = Lq.D.row(i).dot(x_) - Lq.f[i];
      if (q < p) rhs -= Lq.v_star[i] + settings_.frozen_margin * Lq.D.row(i).norm();
    }
  }
}

void HierarchicalQp::SolveLevel(int p) {
  Level& L = levels_[p];
  HoLevelReport& report = L.report;
  report = HoLevelReport{};
  auto freeze_slacks = [&] {
    for (int i = 0; i < L.k; ++i) {
      L.v_star[i] = Ignored(L.f[i]) ? 0.0 : std::max(0.0, L.D.row(i).dot(x_) - L.f[i]);
    }
    report.max_slack = L.k > 0 ? L.v_star.maxCoeff() : 0.0;
    report.null_space_dim = rank_;
  };
  if (rank_ == 0 || (L.m == 0 && L.k == 0)) {
    report.status = rank_ == 0 ? HoLevelStatus::kNoFreedom : HoLevelStatus::kSolved;
    freeze_slacks();
    return;
  }

  // equality task in z: 1/2 |A Z z + (A x* - b)|^2
  const int r = rank_;
  AZ_.resize(L.m, n_);
  L.H.setZero();
  L.g.setZero();
  if (L.m > 0) {
    AZ_.rightCols(n_ - r).setZero();
    AZ_.leftCols(r).noalias() = L.A * Z_.leftCols(r);
    residual_.head(L.m).noalias() = L.A * x_;
    residual_.head(L.m) -= L.b;
    L.H.topLeftCorner(r, r).noalias() = AZ_.leftCols(r).transpose() * AZ_.leftCols(r);
    L.g.head(r).noalias() = AZ_.leftCols(r).transpose() * residual_.head(L.m);
  }
  const double eps = Regularization(L.H, n_);
  L.H.diagonal().array() += eps;
  BuildInequalities(p);

  // hard rows first when that is exact (no equality task to trade slack against)
  const Eigen::VectorXd* z = nullptr;
  bool used_slack = false;
  if (L.k == 0 || L.m == 0) {
    const qp::QpStatus status =
        SolveRefined(L.solver, L.H, L.g, L.g_work, L.A_in, L.b_in, eps, L.z, report.qp_iterations);
    report.qp_status = status;
    if (status == qp::QpStatus::kOptimal) z = &L.z;
  }
  if (z == nullptr && L.k > 0) {
    // slack QP over (z, v): own rows -D Z z + v >= D x* - f
    L.H_slack.setZero();
    L.H_slack.topLeftCorner(n_, n_) = L.H;
    L.H_slack.diagonal().tail(L.k).array() = 1.0 + eps;
    L.g_slack.head(n_) = L.g;
    L.g_slack.tail(L.k).setZero();
    L.A_in_slack.leftCols(n_) = L.A_in;
    L.A_in_slack.rightCols(L.k).setZero();
    L.A_in_slack.block(L.first_row, n_, L.k, L.k).diagonal().setOnes();
    const qp::QpStatus status = SolveRefined(L.slack_solver, L.H_slack, L.g_slack, L.g_slack_work, L.A_in_slack, L.b_in,
                                             eps, L.z_slack, report.qp_iterations);
    report.qp_status = status;
    if (status == qp::QpStatus::kOptimal) {
      z = &L.z_slack;
      used_slack = true;
    }
  }
  if (z == nullptr) {
    report.status = HoLevelStatus::kFailed;
    freeze_slacks();
    return;
  }

  x_.noalias() += Z_.leftCols(r) * z->head(r);
  freeze_slacks();
  report.status = used_slack && report.max_slack > 0 ? HoLevelStatus::kSolvedWithSlack : HoLevelStatus::kSolved;
  if (L.m > 0) ReduceNullSpace(AZ_);
  report.null_space_dim = rank_;
}

qp::QpStatus HierarchicalQp::SolveRefined(qp::DenseQpSolver& solver, const Eigen::MatrixXd& H, const Eigen::VectorXd& g,
                                          Eigen::VectorXd& g_work, const Eigen::MatrixXd& A_in,
                                          const Eigen::VectorXd& b_in, double eps, Eigen::VectorXd& z,
                                          int& iterations) {
  if (!solver.FactorizeHessian(H)) return solver.status();
  const auto no_rows = A_in.topRows(0);
  const auto no_rhs = b_in.head(0);
  qp::QpStatus status = solver.Solve(g, no_rows, no_rhs, A_in, b_in, z);
  iterations += solver.iterations();
  for (int pass = 0; pass < settings_.refinement_iterations && status == qp::QpStatus::kOptimal; ++pass) {
    // minimiser of f(z) + eps/2 |z - z_k|^2 with the same Hessian H = H_f + eps I
    g_work = g;
    g_work.noalias() -= eps * z;
    solver.SetWarmStart(solver.active_set());
    status = solver.Solve(g_work, no_rows, no_rhs, A_in, b_in, z);
    iterations += solver.iterations();
  }
  return status;
}

void HierarchicalQp::ReduceNullSpace(const TaskMatrix& AZ) {
  const int r = rank_;
  const int m = static_cast<int>(AZ.rows());
  NT_.resize(r, m);
  NT_ = AZ.leftCols(r).transpose();
  qr_.setThreshold(settings_.rank_tolerance);
  qr_.compute(NT_);
  const int k = static_cast<int>(qr_.rank());
  if (k == 0) return;
  Q_.resize(r, r);
  Q_ = qr_.householderQ();
  Z_next_.setZero(n_, n_);
  if (r - k > 0) Z_next_.leftCols(r - k).noalias() = Z_.leftCols(r) * Q_.rightCols(r - k);
  Z_ = Z_next_;
  rank_ = r - k;
}

}  // namespace stride::wbc
