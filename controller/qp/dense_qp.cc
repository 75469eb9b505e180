// Goldfarb-Idnani dual active-set method (Goldfarb & Idnani, Math. Prog. 27, 1983).
//
// The solver keeps J = L^{-T} Q and the upper triangular R with Q' L^{-1} N = [R; 0],
// where H = L L' and N holds the active constraint normals as columns. For a candidate
// normal a, d = J' a splits into d1 (first q entries) and d2; then
//   primal step direction  z = J2 d2          (moves along the active manifold),
//   dual step direction    r = R^{-1} d1      (how active multipliers must change).
// Adding a constraint zeroes d2 below its first entry with a Householder reflection
// applied to the trailing columns of J; dropping one restores R's triangular form with rotations on rows
// of R and the matching columns of J. Every update is O(n^2).
#include "qp/dense_qp.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace stride::qp {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// Rotation [c s; -s c] that maps (a, b) to (hypot(a, b), 0).
struct Givens {
  double c = 1.0;
  double s = 0.0;
};

Givens MakeGivens(double a, double b, double* h) {
  *h = std::hypot(a, b);
  // hypot of two finite numbers is zero only when both are: nothing to rotate.
  if (!(*h > 0.0)) return {};
  return {a / *h, b / *h};
}

// (x, y) <- (c x + s y, -s x + c y) on two contiguous columns of length n.
void RotateColumns(double* __restrict x, double* __restrict y, int n, const Givens& g) {
  for (int k = 0; k < n; ++k) {
    const double a = x[k];
    const double b = y[k];
    x[k] = g.c * a + g.s * b;
    y[k] = -g.s * a + g.c * b;
  }
}

// J(:, j) -= v_j w for j < cols, J column-major with leading dimension n (J2 P of the
// Householder update). Two columns per pass share the loads of w.
void RankOneUpdate(double* __restrict J, int n, int cols, const double* __restrict w, const double* __restrict v) {
  int j = 0;
  for (; j + 1 < cols; j += 2) {
    double* __restrict a = J + static_cast<size_t>(j) * n;
    double* __restrict b = a + n;
    const double va = v[j], vb = v[j + 1];
    for (int i = 0; i < n; ++i) {
      a[i] -= va * w[i];
      b[i] -= vb * w[i];
    }
  }
  if (j < cols) {
    double* __restrict a = J + static_cast<size_t>(j) * n;
    const double va = v[j];
    for (int i = 0; i < n; ++i) a[i] -= va * w[i];
  }
}

// d_i = J(:, i)' a for i < n over the nonzeros (cols, vals) of a; two columns of J per
// pass share the loads of the nonzeros.
void SparseTransposeProduct(const double* __restrict J, int n, const int* __restrict cols,
                            const double* __restrict vals, int count, double* __restrict d) {
  int i = 0;
  for (; i + 1 < n; i += 2) {
    const double* Ja = J + static_cast<size_t>(i) * n;
    const double* Jb = Ja + n;
    double va = 0.0, vb = 0.0;
    for (int k = 0; k < count; ++k) {
      va += vals[k] * Ja[cols[k]];
      vb += vals[k] * Jb[cols[k]];
    }
    d[i] = va;
    d[i + 1] = vb;
  }
  if (i < n) {
    const double* Ja = J + static_cast<size_t>(i) * n;
    double va = 0.0;
    for (int k = 0; k < count; ++k) va += vals[k] * Ja[cols[k]];
    d[i] = va;
  }
}

// sum_k vals[k] x[cols[k]] (two partial sums: half the dependent-add chain)
double SparseDot(const double* __restrict vals, const int* __restrict cols, int count, const double* __restrict x) {
  double a = 0.0, b = 0.0;
  int k = 0;
  for (; k + 1 < count; k += 2) {
    a += vals[k] * x[cols[k]];
    b += vals[k + 1] * x[cols[k + 1]];
  }
  if (k < count) a += vals[k] * x[cols[k]];
  return a + b;
}

}  // namespace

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

struct DenseQpSolver::Problem {
  const Eigen::Ref<const Eigen::VectorXd>& g;
  const Eigen::Ref<const Eigen::MatrixXd>& A_eq;
  const Eigen::Ref<const Eigen::VectorXd>& b_eq;
  const Eigen::Ref<const Eigen::MatrixXd>& A_in;
  const Eigen::Ref<const Eigen::VectorXd>& b_in;
  const Eigen::Ref<const Eigen::VectorXd>* lb;  // both null when there are no bounds
  const Eigen::Ref<const Eigen::VectorXd>* ub;
};

void DenseQpSolver::Configure(int n, int n_eq, int n_ineq, const QpSettings& settings) {
  if (n < 1 || n_eq < 0 || n_ineq < 0) {
    throw std::invalid_argument("DenseQpSolver::Configure: need n >= 1, n_eq >= 0, n_ineq >= 0");
  }
  if (settings.max_iterations < 0 || !(settings.feasibility_tolerance > 0.0) || !(settings.pd_tolerance > 0.0) ||
      !(settings.linear_dependence_tolerance > 0.0) || !(settings.symmetry_tolerance >= 0.0)) {
    throw std::invalid_argument("DenseQpSolver::Configure: max_iterations must be >= 0 and tolerances > 0");
  }
  n_ = n;
  n_eq_ = n_eq;
  n_ineq_ = n_ineq;
  settings_ = settings;
  factorized_ = false;
  factorization_status_ = QpStatus::kNonConvex;

  const int n_ids = n_ineq + 2 * n;  // inequality ids incl. both bound sides
  hessian_.Configure(n);
  factorized_ = false;
  hessian_unchanged_ = false;
  x0_.setZero(n);
  J_.setZero(n, n);
  R_.setZero(n, n);
  d_.setZero(n);
  z_.setZero(n);
  r_.setZero(n);
  u_.setZero(n);
  work_.setZero(n);
  row_.setZero(n);
  householder_.setZero(n);
  householder_w_.setZero(n);
  active_.assign(n, -1);
  n_active_ = 0;
  n_active_eq_ = 0;
  state_.assign(n_ids, RowState::kInactive);
  eq_dependent_.assign(n_eq, 0);
  row_norm_eq_.setZero(n_eq);
  eq_cache_valid_ = false;
  A_eq_cache_.setZero(n_eq, n);
  J_eq_cache_.setZero(n_eq > 0 ? n : 0, n_eq > 0 ? n : 0);
  R_eq_cache_.setZero(std::min(n, n_eq), std::min(n, n_eq));
  active_eq_cache_.assign(n_eq, -1);
  eq_dependent_cache_.assign(n_eq, 0);
  n_active_eq_cache_ = 0;
  previous_valid_ = false;
  n_previous_active_ = 0;
  n_previous_active_eq_ = 0;
  active_rows_.setZero(n, n);
  requested_.assign(n_ids, 0);
  row_norm_in_.setZero(n_ineq);
  slack_in_.setZero(n_ineq);
  sparse_count_.assign(n_ineq, 0);
  sparse_col_.assign(static_cast<size_t>(n_ineq) * n, 0);
  sparse_val_.setZero(static_cast<Eigen::Index>(n_ineq) * n);
  sparse_rows_ = false;
  pattern_set_ = false;
  pattern_ptr_ = {};
  pattern_col_ = {};
  warm_.assign(n_ids, -1);
  n_warm_ = 0;
  warm_pending_ = false;
  status_ = QpStatus::kInvalidInput;
  iterations_ = 0;
  objective_ = 0.0;
  active_out_.assign(n, -1);
  n_active_out_ = 0;
  y_eq_.setZero(n_eq);
  y_in_.setZero(n_ineq);
  z_bound_.setZero(n);
}

bool DenseQpSolver::FactorizeHessian(const Eigen::MatrixXd& H) {
  const int whole[1] = {n_};
  return FactorizeImpl(H, whole, /*reuse=*/false);
}

bool DenseQpSolver::FactorizeHessian(const Eigen::MatrixXd& H, std::span<const int> block_sizes) {
  return FactorizeImpl(H, block_sizes, /*reuse=*/true);
}

bool DenseQpSolver::FactorizeImpl(const Eigen::MatrixXd& H, std::span<const int> block_sizes, bool reuse) {
  hessian_unchanged_ = false;
  if (n_ == 0) {
    factorized_ = false;
    factorization_status_ = QpStatus::kInvalidInput;
    return false;
  }
  const BlockCholesky::Result result =
      hessian_.Factorize(H, block_sizes, settings_.symmetry_tolerance, settings_.pd_tolerance, reuse && factorized_);
  if (result == BlockCholesky::Result::kUnchanged) {
    // same H: every cached factorisation built on it stays valid
    hessian_unchanged_ = true;
    return true;
  }
  eq_cache_valid_ = false;
  previous_valid_ = false;
  factorized_ = result == BlockCholesky::Result::kFactorized;
  factorization_status_ = factorized_                                      ? QpStatus::kOptimal
                          : result == BlockCholesky::Result::kInvalidInput ? QpStatus::kInvalidInput
                                                                           : QpStatus::kNonConvex;
  return factorized_;
}

void DenseQpSolver::SetWarmStart(std::span<const int> active_inequalities) {
  n_warm_ = std::min<int>(static_cast<int>(active_inequalities.size()), static_cast<int>(warm_.size()));
  std::copy_n(active_inequalities.begin(), n_warm_, warm_.begin());
  warm_pending_ = true;
}

void DenseQpSolver::SetInequalitySparsity(std::span<const int> row_ptr, std::span<const int> col_index) {
  pattern_set_ = false;
  if (row_ptr.empty() && col_index.empty()) return;
  if (static_cast<int>(row_ptr.size()) != n_ineq_ + 1 || row_ptr[0] != 0 ||
      row_ptr[n_ineq_] != static_cast<int>(col_index.size())) {
    throw std::invalid_argument(
        "DenseQpSolver::SetInequalitySparsity: need n_ineq + 1 row "
        "offsets from 0 to the number of column indices");
  }
  bool bad = false;
  for (int j = 0; j < n_ineq_ && !bad; ++j) {
    const int begin = row_ptr[j], end = row_ptr[j + 1];
    bad = end < begin || end - begin > n_ || end > static_cast<int>(col_index.size());
    if (bad) break;     // the offsets are wrong: do not read columns through them
    int previous = -1;  // increasing from 0 to n - 1 (hence within range, no duplicates)
    for (int k = begin; k < end; ++k) {
      const int c = col_index[k];
      bad |= c <= previous;
      previous = c;
    }
    bad |= previous >= n_;
  }
  if (bad) {
    throw std::invalid_argument(
        "DenseQpSolver::SetInequalitySparsity: row offsets must not decrease and a row's "
        "columns must increase within [0, n)");
  }
  pattern_ptr_ = row_ptr;
  pattern_col_ = col_index;
  pattern_set_ = true;
}

void DenseQpSolver::ClearWarmStart() {
  n_warm_ = 0;
  warm_pending_ = false;
}

QpStatus DenseQpSolver::Solve(const Eigen::Ref<const Eigen::VectorXd>& g, const Eigen::Ref<const Eigen::MatrixXd>& A_eq,
                              const Eigen::Ref<const Eigen::VectorXd>& b_eq,
                              const Eigen::Ref<const Eigen::MatrixXd>& A_in,
                              const Eigen::Ref<const Eigen::VectorXd>& b_in, Eigen::VectorXd& x) {
  const Problem problem{g, A_eq, b_eq, A_in, b_in, nullptr, nullptr};
  return SolveImpl(problem, x);
}

QpStatus DenseQpSolver::Solve(const Eigen::Ref<const Eigen::VectorXd>& g, const Eigen::Ref<const Eigen::MatrixXd>& A_eq,
                              const Eigen::Ref<const Eigen::VectorXd>& b_eq,
                              const Eigen::Ref<const Eigen::MatrixXd>& A_in,
                              const Eigen::Ref<const Eigen::VectorXd>& b_in,
                              const Eigen::Ref<const Eigen::VectorXd>& lb, const Eigen::Ref<const Eigen::VectorXd>& ub,
                              Eigen::VectorXd& x) {
  const Problem problem{g, A_eq, b_eq, A_in, b_in, &lb, &ub};
  return SolveImpl(problem, x);
}

QpStatus DenseQpSolver::Solve(const Eigen::MatrixXd& H, const Eigen::Ref<const Eigen::VectorXd>& g,
                              const Eigen::Ref<const Eigen::MatrixXd>& A_eq,
                              const Eigen::Ref<const Eigen::VectorXd>& b_eq,
                              const Eigen::Ref<const Eigen::MatrixXd>& A_in,
                              const Eigen::Ref<const Eigen::VectorXd>& b_in, Eigen::VectorXd& x) {
  FactorizeHessian(H);
  return Solve(g, A_eq, b_eq, A_in, b_in, x);
}

double DenseQpSolver::ConstraintRhs(const Problem& p, int c) const {
  if (c < n_eq_) return p.b_eq(c);
  const int j = c - n_eq_;
  if (j < n_ineq_) return p.b_in(j);
  if (j < n_ineq_ + n_) return (*p.lb)(j - n_ineq_);
  return -(*p.ub)(j - n_ineq_ - n_);
}

double DenseQpSolver::ConstraintValue(const Problem& p, int c, const Eigen::VectorXd& x) const {
  if (c < n_eq_) return p.A_eq.row(c).dot(x) - p.b_eq(c);
  const int j = c - n_eq_;
  if (j < n_ineq_) {
    if (!sparse_rows_) return p.A_in.row(j).dot(x) - p.b_in(j);
    const size_t base = static_cast<size_t>(j) * n_;
    return SparseDot(&sparse_val_[base], &sparse_col_[base], sparse_count_[j], x.data()) - p.b_in(j);
  }
  if (j < n_ineq_ + n_) return x(j - n_ineq_) - (*p.lb)(j - n_ineq_);
  return (*p.ub)(j - n_ineq_ - n_) - x(j - n_ineq_ - n_);
}

void DenseQpSolver::ComputeD(const Problem& p, int c) {
  const int j = c - n_eq_;
  if (c >= n_eq_ && j < n_ineq_ && sparse_rows_) {
    // d_i = J(:, i)' a over the nonzeros of a only
    const size_t base = static_cast<size_t>(j) * n_;
    SparseTransposeProduct(J_.data(), n_, &sparse_col_[base], &sparse_val_[base], sparse_count_[j], d_.data());
  } else if (c < n_eq_ || j < n_ineq_) {
    // copy the (strided) row first so the product runs on contiguous memory
    if (c < n_eq_) {
      row_ = p.A_eq.row(c).transpose();
    } else {
      row_ = p.A_in.row(j).transpose();
    }
    d_.noalias() = J_.transpose() * row_;
  } else if (j < n_ineq_ + n_) {
    d_ = J_.row(j - n_ineq_).transpose();
  } else {
    d_ = -J_.row(j - n_ineq_ - n_).transpose();
  }
}

bool DenseQpSolver::AddToActiveSet(int c, bool z_is_step) {
  const int q = n_active_;
  const int rest = n_ - q;
  const double d_norm = d_.norm();
  const double d2_norm = d_.tail(rest).norm();
  if (q >= n_ || !(d2_norm > settings_.linear_dependence_tolerance * d_norm)) return false;
  // map d2 = d_(q:n) to -sign(alpha) |d2| e_1 with one Householder reflection
  // P = I - beta v v', v = d2 + sign(alpha) |d2| e_1 (no cancellation, |v_1| >= |d2|),
  // applied to J's trailing columns alike (J2 <- J2 P) so that d = J' a still holds;
  // then flip column q if needed so that R's new diagonal entry is +|d2|.
  // Cost 4 n (n - q) flops in two BLAS-2 passes (cheaper than n - q Givens rotations);
  // J2 v comes for free from the primal step z = J2 d2 when the caller has it.
  const double alpha = d_(q);
  const double sigma = rest > 1 ? d_.tail(rest - 1).squaredNorm() : 0.0;
  const double sign = alpha >= 0.0 ? 1.0 : -1.0;
  if (sigma > 0.0) {
    const double v1 = alpha + sign * d2_norm;
    auto v = householder_.head(rest);  // scaled to v_1 = 1
    v(0) = 1.0;
    v.tail(rest - 1) = d_.tail(rest - 1) / v1;
    const double beta = 2.0 * v1 * v1 / (sigma + v1 * v1);
    if (z_is_step) {
      // J2 v = (J2 d2 + sign |d2| J2 e_1) / v1
      householder_w_ = (beta / v1) * (z_ + (sign * d2_norm) * J_.col(q));
    } else {
      householder_w_.noalias() = J_.rightCols(rest) * v;
      householder_w_ *= beta;
    }
    RankOneUpdate(J_.col(q).data(), n_, rest, householder_w_.data(), v.data());
    if (sign > 0.0) J_.col(q) = -J_.col(q);
  } else if (alpha < 0.0) {
    J_.col(q) = -J_.col(q);  // the reflection x_1 -> -x_1
  }
  d_(q) = d2_norm;
  d_.tail(rest - 1).setZero();
  R_.col(q).head(q + 1) = d_.head(q + 1);
  active_[q] = c;
  ++n_active_;
  if (c < n_eq_) {
    ++n_active_eq_;
  } else {
    state_[c - n_eq_] = RowState::kActive;
  }
  return true;
}

void DenseQpSolver::RemoveFromActiveSet(int position) {
  const int q = n_active_;
  const int c = active_[position];
  if (c >= n_eq_) state_[c - n_eq_] = RowState::kInactive;
  for (int k = position; k + 1 < q; ++k) {
    R_.col(k).head(k + 2) = R_.col(k + 1).head(k + 2);
    active_[k] = active_[k + 1];
    u_(k) = u_(k + 1);
  }
  // columns position..q-2 now carry one subdiagonal entry each: rotate it away
  for (int k = position; k + 1 < q; ++k) {
    double h = 0.0;
    const Givens rot = MakeGivens(R_(k, k), R_(k + 1, k), &h);
    R_(k, k) = h;
    R_(k + 1, k) = 0.0;
    for (int col = k + 1; col + 1 < q; ++col) {
      const double a = R_(k, col);
      const double b = R_(k + 1, col);
      R_(k, col) = rot.c * a + rot.s * b;
      R_(k + 1, col) = -rot.s * a + rot.c * b;
    }
    RotateColumns(J_.col(k).data(), J_.col(k + 1).data(), n_, rot);
  }
  R_.col(q - 1).setZero();
  u_(q - 1) = 0.0;
  --n_active_;
}

void DenseQpSolver::SolveOnActiveSet(const Problem& p, Eigen::VectorXd& x) {
  const int q = n_active_;
  auto w = r_.head(q);
  for (int i = 0; i < q; ++i) w(i) = -ConstraintValue(p, active_[i], x0_);
  R_.topLeftCorner(q, q).triangularView<Eigen::Upper>().transpose().solveInPlace(w);
  x = x0_;
  x.noalias() += J_.leftCols(q) * w;
  u_.head(q) = w;
  R_.topLeftCorner(q, q).triangularView<Eigen::Upper>().solveInPlace(u_.head(q));
}

QpStatus DenseQpSolver::Prepare(const Problem& p) {
  // sizes and finiteness (the contract: NaN anywhere is invalid input)
  if (n_ == 0) return QpStatus::kInvalidInput;
  if (!factorized_) return factorization_status_;
  if (p.g.size() != n_ || p.A_eq.rows() != n_eq_ || p.b_eq.size() != n_eq_ || p.A_in.rows() != n_ineq_ ||
      p.b_in.size() != n_ineq_ || (n_eq_ > 0 && p.A_eq.cols() != n_) || (n_ineq_ > 0 && p.A_in.cols() != n_)) {
    return QpStatus::kInvalidInput;
  }
  // (A_in's entries are checked in the scan below)
  if (!p.g.allFinite() || !p.A_eq.allFinite() || !p.b_eq.allFinite() || p.b_in.hasNaN()) {
    return QpStatus::kInvalidInput;
  }
  const bool bounds = p.lb != nullptr;
  if (bounds) {
    const auto& lb = *p.lb;
    const auto& ub = *p.ub;
    if (lb.size() != n_ || ub.size() != n_ || lb.hasNaN() || ub.hasNaN()) {
      return QpStatus::kInvalidInput;
    }
    for (int i = 0; i < n_; ++i) {
      if (lb(i) > ub(i)) return QpStatus::kInvalidInput;
    }
  }
  const int n_ids = bounds ? n_ineq_ + 2 * n_ : n_ineq_;
  if (warm_pending_) {
    for (int k = 0; k < n_warm_; ++k) {
      if (warm_[k] < 0 || warm_[k] >= n_ids) return QpStatus::kInvalidInput;
    }
  }

  // classify rows: a zero row cannot be scaled, it is either void or infeasible
  const double tol = settings_.feasibility_tolerance;
  if (n_eq_ > 0) row_norm_eq_.noalias() = p.A_eq.rowwise().norm();
  // rows with few nonzeros (e.g. splines touching a few states) are kept as sparse
  // copies: their products in the dual loop then cost O(nnz) instead of O(n)
  sparse_rows_ = false;
  if (n_ineq_ > 0) {
    size_t nnz = 0;
    if (pattern_set_) {
      // gather the declared entries (the rest of A_in is zero by the caller's contract)
      // (exact zeros inside the pattern are dropped, as by the scan)
      const double* A = p.A_in.data();
      const Eigen::Index ld = p.A_in.outerStride();
      for (int j = 0; j < n_ineq_; ++j) {
        const size_t base = static_cast<size_t>(j) * n_;
        int count = 0;
        for (int k = pattern_ptr_[j]; k < pattern_ptr_[j + 1]; ++k) {
          const int c = pattern_col_[k];
          const double v = A[c * ld + j];
          if (v == 0.0) continue;
          if (!std::isfinite(v)) return QpStatus::kInvalidInput;
          sparse_col_[base + count] = c;
          sparse_val_[base + count++] = v;
        }
        sparse_count_[j] = count;
        nnz += count;
      }
    }
    if (!pattern_set_) std::fill(sparse_count_.begin(), sparse_count_.end(), 0);
    for (int c = 0; !pattern_set_ && c < n_; ++c) {
      const double* col = p.A_in.data() + static_cast<size_t>(c) * p.A_in.outerStride();
      for (int j = 0; j < n_ineq_; ++j) {
        if (col[j] == 0.0) continue;
        if (!std::isfinite(col[j])) return QpStatus::kInvalidInput;
        const size_t k = static_cast<size_t>(j) * n_ + sparse_count_[j]++;
        sparse_col_[k] = c;
        sparse_val_[k] = col[j];
        ++nnz;
      }
    }
    sparse_rows_ = 4 * nnz < static_cast<size_t>(n_ineq_) * n_;
    if (sparse_rows_) {
      for (int j = 0; j < n_ineq_; ++j) {
        const size_t base = static_cast<size_t>(j) * n_;
        double sq = 0.0;
        for (int k = 0; k < sparse_count_[j]; ++k) sq += sparse_val_[base + k] * sparse_val_[base + k];
        row_norm_in_(j) = std::sqrt(sq);
      }
    } else {
      row_norm_in_.noalias() = p.A_in.rowwise().norm();
    }
  }
  const double eq_scale = n_eq_ > 0 ? std::max(1.0, row_norm_eq_.maxCoeff()) : 1.0;
  const double in_scale = n_ineq_ > 0 ? std::max(1.0, row_norm_in_.maxCoeff()) : 1.0;
  constexpr double kZeroRow = 1e-14;
  for (int k = 0; k < n_eq_; ++k) {
    eq_dependent_[k] = 0;
    if (row_norm_eq_(k) <= kZeroRow * eq_scale) {
      if (std::abs(p.b_eq(k)) > tol) return QpStatus::kInfeasible;
      eq_dependent_[k] = 1;
    }
  }
  std::fill(state_.begin(), state_.end(), RowState::kInactive);
  for (int j = 0; j < n_ineq_; ++j) {
    if (p.b_in(j) == -kInf) {
      state_[j] = RowState::kIgnored;
    } else if (row_norm_in_(j) <= kZeroRow * in_scale) {
      if (p.b_in(j) > tol) return QpStatus::kInfeasible;
      state_[j] = RowState::kIgnored;
    } else if (p.b_in(j) == kInf) {
      return QpStatus::kInfeasible;
    }
  }
  for (int i = 0; i < n_; ++i) {
    RowState& lower = state_[n_ineq_ + i];
    RowState& upper = state_[n_ineq_ + n_ + i];
    if (!bounds) {
      lower = RowState::kIgnored;
      upper = RowState::kIgnored;
      continue;
    }
    if ((*p.lb)(i) == -kInf) lower = RowState::kIgnored;
    if ((*p.ub)(i) == kInf) upper = RowState::kIgnored;
    if ((*p.lb)(i) == kInf || (*p.ub)(i) == -kInf) return QpStatus::kInfeasible;
  }
  return QpStatus::kOptimal;
}

QpStatus DenseQpSolver::SolveImpl(const Problem& p, Eigen::VectorXd& x) {
  if (x.size() != n_) x.resize(n_);
  iterations_ = 0;
  const QpStatus prepared = Prepare(p);
  if (prepared != QpStatus::kOptimal) {
    x.setZero();
    n_active_ = 0;
    n_active_eq_ = 0;
    previous_valid_ = false;
    warm_pending_ = false;
    return Finish(p, x, prepared);
  }
  const bool bounds = p.lb != nullptr;
  const int m = n_eq_ + n_ineq_ + (bounds ? n_ : 0);
  const int max_iterations = settings_.max_iterations > 0 ? settings_.max_iterations : std::max(50, 5 * (n_ + m));

  const int n_warm = SelectWarmStart();

  // unconstrained minimiser x0 = -H^{-1} g from the stored factorisation
  x0_ = -p.g;
  hessian_.SolveInPlace(x0_);
  u_.setZero();
  StartFactorization(p, n_warm);
  AddWarmStartRows(p, n_warm);
  SolveOnActiveSet(p, x);
  DropNegativeWarmRows(p, x);
  if (!DependentEqualitiesHold(p, x)) return Finish(p, x, QpStatus::kInfeasible);

  // main dual loop: add the most violated (row-norm scaled) constraint each pass
  while (true) {
    const int p_id = MostViolatedConstraint(p, x);
    if (p_id < 0) return Finish(p, x, QpStatus::kOptimal);
    if (iterations_ >= max_iterations) return Finish(p, x, QpStatus::kIterationLimit);
    const QpStatus step = StepToConstraint(p, n_eq_ + p_id, max_iterations, x);
    if (step != QpStatus::kOptimal) return Finish(p, x, step);
  }
}

int DenseQpSolver::SelectWarmStart() {
  // warm-start candidates: an explicit request wins over the previous active set
  int n_warm = 0;
  if (warm_pending_) {
    n_warm = n_warm_;
  } else if (settings_.warm_start_from_previous) {
    n_warm = std::min<int>(n_active_out_, static_cast<int>(warm_.size()));
    std::copy_n(active_out_.begin(), n_warm, warm_.begin());
  }
  warm_pending_ = false;
  return n_warm;
}

void DenseQpSolver::StartFactorization(const Problem& p, int n_warm) {
  for (int k = 0; k < n_warm; ++k) {
    if (warm_[k] >= 0 && warm_[k] < static_cast<int>(requested_.size())) requested_[warm_[k]] = 1;
  }

  // Equalities first (never dropped); a dependent row is checked for consistency below.
  // Two reuse levels, both keyed on exact comparisons of the input data (identity of
  // the rows, not a numerical decision):
  //  - the equality factorisation depends only on H and A_eq: cached for every solve;
  //  - when warm-starting, J and R still hold the previous solve's factorisation of
  //    its final active list. Any prefix of that list is itself a valid factorisation
  //    (R's leading block, J's trailing columns span the complement), so the longest
  //    prefix of requested, unchanged rows is kept by truncation, at no cost.
  const bool eq_same = n_eq_ == 0 || (eq_cache_valid_ && p.A_eq == A_eq_cache_);
  if (eq_same && n_eq_ > 0) {
    std::copy(eq_dependent_cache_.begin(), eq_dependent_cache_.end(), eq_dependent_.begin());
  }
  if (eq_same && previous_valid_ && n_warm > 0) {
    int keep = n_previous_active_eq_;
    for (int i = keep; i < n_previous_active_; ++i) {
      const int id = active_[i] - n_eq_;
      if (!requested_[id] || state_[id] != RowState::kInactive) break;
      if (id < n_ineq_ && !(p.A_in.row(id) == active_rows_.row(i))) break;
      state_[id] = RowState::kActive;
      ++keep;
    }
    n_active_ = keep;
    n_active_eq_ = n_previous_active_eq_;
  } else if (eq_same && n_eq_ > 0) {
    J_ = J_eq_cache_;
    const int q = n_active_eq_cache_;
    R_.topLeftCorner(q, q) = R_eq_cache_.topLeftCorner(q, q);
    std::copy_n(active_eq_cache_.begin(), q, active_.begin());
    n_active_ = q;
    n_active_eq_ = q;
  } else {
    J_ = hessian_.inverse_transpose_factor();
    n_active_ = 0;
    n_active_eq_ = 0;
    for (int k = 0; k < n_eq_; ++k) {
      if (eq_dependent_[k]) continue;
      ComputeD(p, k);
      if (!AddToActiveSet(k)) eq_dependent_[k] = 1;
    }
    if (n_eq_ > 0) {
      const int q = n_active_eq_;
      A_eq_cache_ = p.A_eq;
      J_eq_cache_ = J_;
      R_eq_cache_.topLeftCorner(q, q) = R_.topLeftCorner(q, q);
      std::copy_n(active_.begin(), q, active_eq_cache_.begin());
      std::copy(eq_dependent_.begin(), eq_dependent_.end(), eq_dependent_cache_.begin());
      n_active_eq_cache_ = q;
      eq_cache_valid_ = true;
    }
  }
  // from here on J_, R_ and active_ always describe one consistent factorisation
  previous_valid_ = true;
}

void DenseQpSolver::AddWarmStartRows(const Problem& p, int n_warm) {
  // remaining warm-start rows, skipping duplicates, void rows and dependent normals
  for (int k = 0; k < n_warm; ++k) {
    const int id = warm_[k];
    if (id < 0 || id >= static_cast<int>(state_.size())) continue;
    requested_[id] = 0;
    if (state_[id] != RowState::kInactive) continue;
    ComputeD(p, n_eq_ + id);
    AddToActiveSet(n_eq_ + id);
  }
}

void DenseQpSolver::DropNegativeWarmRows(const Problem& p, Eigen::VectorXd& x) {
  // GI needs dual feasibility: drop warm rows with negative multipliers one at a time
  // (most negative first) and re-solve, until every active inequality has u >= 0.
  while (n_active_ > n_active_eq_) {
    int worst = -1;
    double worst_u = 0.0;
    for (int i = n_active_eq_; i < n_active_; ++i) {
      if (u_(i) < worst_u) {
        worst_u = u_(i);
        worst = i;
      }
    }
    if (worst < 0) break;
    RemoveFromActiveSet(worst);
    SolveOnActiveSet(p, x);
  }
}

bool DenseQpSolver::DependentEqualitiesHold(const Problem& p, const Eigen::VectorXd& x) const {
  const double tol = settings_.feasibility_tolerance;
  for (int k = 0; k < n_eq_; ++k) {
    if (!eq_dependent_[k]) continue;
    const double norm = row_norm_eq_(k);
    const double residual = norm > 0.0 ? ConstraintValue(p, k, x) / norm : p.b_eq(k);
    if (std::abs(residual) > tol) return false;
  }
  return true;
}

int DenseQpSolver::MostViolatedConstraint(const Problem& p, const Eigen::VectorXd& x) {
  const bool bounds = p.lb != nullptr;
  const double tol = settings_.feasibility_tolerance;
  if (n_ineq_ > 0 && sparse_rows_) {
    for (int j = 0; j < n_ineq_; ++j) {
      if (state_[j] != RowState::kInactive) continue;
      const size_t base = static_cast<size_t>(j) * n_;
      slack_in_(j) = SparseDot(&sparse_val_[base], &sparse_col_[base], sparse_count_[j], x.data()) - p.b_in(j);
    }
  } else if (n_ineq_ > 0) {
    slack_in_.noalias() = p.A_in * x;
    slack_in_ -= p.b_in;
  }
  int p_id = -1;
  double most_violated = -tol;
  for (int j = 0; j < n_ineq_; ++j) {
    if (state_[j] != RowState::kInactive) continue;
    const double v = slack_in_(j) / row_norm_in_(j);
    if (v < most_violated) {
      most_violated = v;
      p_id = j;
    }
  }
  if (bounds) {
    for (int i = 0; i < n_; ++i) {
      if (state_[n_ineq_ + i] == RowState::kInactive) {
        const double v = x(i) - (*p.lb)(i);
        if (v < most_violated) {
          most_violated = v;
          p_id = n_ineq_ + i;
        }
      }
      if (state_[n_ineq_ + n_ + i] == RowState::kInactive) {
        const double v = (*p.ub)(i)-x(i);
        if (v < most_violated) {
          most_violated = v;
          p_id = n_ineq_ + n_ + i;
        }
      }
    }
  }
  return p_id;
}

QpStatus DenseQpSolver::StepToConstraint(const Problem& p, int c, int max_iterations, Eigen::VectorXd& x) {
  double u_p = 0.0;  // multiplier of the entering constraint
  while (true) {
    // the step is recomputed from scratch after every drop: reusing the previous
    // direction after a degenerate (dependent) rejection is a classic GI bug
    const int q = n_active_;
    ComputeD(p, c);
    const double d_norm = d_.norm();
    const double d2_sq = d_.tail(n_ - q).squaredNorm();
    const bool dependent =
        !(d2_sq > settings_.linear_dependence_tolerance * settings_.linear_dependence_tolerance * d_norm * d_norm);
    if (q > 0) {
      r_.head(q) = d_.head(q);
      R_.topLeftCorner(q, q).triangularView<Eigen::Upper>().solveInPlace(r_.head(q));
    }
    // partial (dual) step: largest t keeping active inequality multipliers >= 0
    double t1 = kInf;
    int drop = -1;
    const double r_floor = q > n_active_eq_
                               ? 1e-14 * std::max(1.0, r_.segment(n_active_eq_, q - n_active_eq_).cwiseAbs().maxCoeff())
                               : 0.0;
    for (int i = n_active_eq_; i < q; ++i) {
      if (r_(i) > r_floor) {
        // clamp: a multiplier at -1e-17 from rounding must not produce a negative step
        const double ratio = std::max(u_(i), 0.0) / r_(i);
        if (ratio < t1) {
          t1 = ratio;
          drop = i;
        }
      }
    }
    // full (primal) step: makes the entering constraint active
    double t2 = kInf;
    if (!dependent) {
      const double s = ConstraintValue(p, c, x);
      t2 = std::max(-s / d2_sq, 0.0);
    }
    if (drop < 0 && dependent) return QpStatus::kInfeasible;
    if (iterations_ >= max_iterations) return QpStatus::kIterationLimit;
    ++iterations_;
    if (dependent) {
      // dual-only step: x stays, multipliers move, the blocking row leaves
      u_.head(q) -= t1 * r_.head(q);
      u_p += t1;
      RemoveFromActiveSet(drop);
      continue;
    }
    const double t = std::min(t1, t2);
    z_.noalias() = J_.rightCols(n_ - q) * d_.tail(n_ - q);
    x += t * z_;
    u_.head(q) -= t * r_.head(q);
    u_p += t;
    if (t2 <= t1) {
      // d_ is still J' a_c and z_ = J2 d2 for the current J, as AddToActiveSet needs
      if (!AddToActiveSet(c, /*z_is_step=*/true)) return QpStatus::kInfeasible;
      u_(n_active_ - 1) = u_p;
      return QpStatus::kOptimal;
    }
    RemoveFromActiveSet(drop);
  }
}

QpStatus DenseQpSolver::Finish(const Problem& p, const Eigen::VectorXd& x, QpStatus status) {
  if (previous_valid_) {
    // remember the rows behind the final factorisation for the next warm start
    for (int i = n_active_eq_; i < n_active_; ++i) {
      const int id = active_[i] - n_eq_;
      if (id < n_ineq_) active_rows_.row(i) = p.A_in.row(id);
    }
    n_previous_active_ = n_active_;
    n_previous_active_eq_ = n_active_eq_;
  }
  StoreResults(p, x, status);
  return status;
}

void DenseQpSolver::StoreResults(const Problem& p, const Eigen::VectorXd& x, QpStatus status) {
  status_ = status;
  y_eq_.setZero();
  y_in_.setZero();
  z_bound_.setZero();
  n_active_out_ = 0;
  if (status == QpStatus::kInvalidInput) {
    objective_ = std::numeric_limits<double>::quiet_NaN();
    return;
  }
  for (int i = 0; i < n_active_; ++i) {
    const int c = active_[i];
    if (c < n_eq_) {
      y_eq_(c) = u_(i);
      continue;
    }
    const int j = c - n_eq_;
    active_out_[n_active_out_++] = j;
    if (j < n_ineq_) {
      y_in_(j) = u_(i);
    } else if (j < n_ineq_ + n_) {
      z_bound_(j - n_ineq_) += u_(i);
    } else {
      z_bound_(j - n_ineq_ - n_) -= u_(i);
    }
  }
  if (factorized_) {
    hessian_.Multiply(x, work_);
    objective_ = 0.5 * x.dot(work_) + p.g.dot(x);
  } else {
    objective_ = std::numeric_limits<double>::quiet_NaN();
  }
}

}  // namespace stride::qp
