#include "motion/sqp_solver.h"

#include <Eigen/Dense>
#include <algorithm>
#include <chrono>
#include <cmath>

namespace stride::motion {

const char* ToString(SolveStatus status) {
  switch (status) {
    case SolveStatus::kConverged: return "converged";
    case SolveStatus::kIterationLimit: return "iteration-limit";
    case SolveStatus::kTimeLimit: return "time-limit";
    case SolveStatus::kLineSearchFailed: return "line-search-failed";
    case SolveStatus::kQpFailed: return "qp-failed";
    case SolveStatus::kIpoptFailed: return "ipopt-failed";
  }
  return "unknown";
}

void SqpSolver::Configure(const MotionProblem& p, const SqpSettings& settings) {
  settings_ = settings;
  const int n_full = p.num_variables(), m = p.num_inequalities(), n_eq_full = p.num_equalities();
  // the coupled variables (a prefix) go to the SQP's QP, the separable block (a suffix)
  // to its own QP, solved once per Solve()
  const int n_s = p.separable_variables(), n_eq_s = p.separable_equalities();
  const int n = n_full - n_s, n_eq = n_eq_full - n_eq_s;
  // pool slot of this shape, else the least recently used one
  int slot_index = -1;
  for (int i = 0; i < kPoolSize; ++i) {
    if (slots_[i].n == n && slots_[i].m == m && slots_[i].n_eq == n_eq && slots_[i].n_s == n_s &&
        slots_[i].n_eq_s == n_eq_s) {
      slot_index = i;
    }
  }
  if (slot_index < 0) {
    slot_index = 0;
    for (int i = 1; i < kPoolSize; ++i) {
      if (slots_[i].last_use < slots_[slot_index].last_use) slot_index = i;
    }
    Slot& s = slots_[slot_index];
    qp::QpSettings qs;
    qs.warm_start_from_previous = true;
    s.qp.Configure(n, n_eq, m, qs);
    s.H.setZero(n, n);
    s.H_modified.resize(0, 0);
    s.n = n;
    s.m = m;
    s.n_eq = n_eq;
    s.n_s = n_s;
    s.n_eq_s = n_eq_s;
    if (n_s > 0) {
      s.qp_separable.Configure(n_s, n_eq_s, 0, qp::QpSettings{});
      s.H_separable.setZero(n_s, n_s);
    }
    s.separable_factorized = false;
    s.factorized = false;
    s.has_active_set = false;
    ++qp_configurations_;
  }
  current_ = slot_index;
  Slot& s = slots_[current_];
  s.last_use = ++use_counter_;

  // H = Q + reg I is block-diagonal (a block per DoF, 1 x 1 per slack); the QP keeps
  // the factor of every block that is bitwise unchanged since its last factorisation
  // (all of them while the phase durations stay), and factorises an identical block
  // (x and y with equal weights) once
  const Eigen::MatrixXd& Q = p.hessian();
  const double reg = settings.hessian_regularization;
  hessian_blocks_.clear();
  int covered = 0;
  for (const int size : p.hessian_block_sizes()) {
    if (covered >= n) break;
    hessian_blocks_.push_back(size);
    covered += size;
  }
  if (covered != n) hessian_blocks_.assign(1, n);
  if (n_s > 0) {
    s.H_separable = Q.bottomRightCorner(n_s, n_s);
    s.H_separable.diagonal().array() += reg;
    const int whole[1] = {n_s};
    s.separable_factorized = s.qp_separable.FactorizeHessian(s.H_separable, whole);
  }
  s.H = Q.topLeftCorner(n, n);
  s.H.diagonal().array() += reg;
  s.factorized = s.qp.FactorizeHessian(s.H, hessian_blocks_);
  s.hessian_modified = false;
  hessian_reused_ = s.factorized && s.qp.hessian_unchanged();
  if (settings.constraint_hessian && s.H_modified.rows() != n) s.H_modified.setZero(n, n);
  if (settings.constraint_hessian && H_constraint_.rows() != n_full) {
    H_constraint_.setZero(n_full, n_full);
  }

  // workspaces: vectors exactly sized (small), the Jacobian in capacity storage
  if (n_full != n_full_ || m != m_ || n_eq_full != n_eq_full_ || n_s != n_s_ || n_eq_s != n_eq_s_) {
    h_.resize(m);
    h_trial_.resize(m);
    grad_.resize(n_full);
    step_.resize(n_full);
    step_c_.resize(n);
    x_.resize(n_full);
    x_trial_.resize(n_full);
    b_eq_.resize(n_eq_full);
    eq_work_.resize(n_eq_full);
    b_in_.resize(m);
    neg_lambda_.resize(m);
    lb_.resize(n);
    ub_.resize(n);
    x_feasible_.resize(n_full);
    kkt_.resize(n_full);
    g_s_.resize(n_s);
    b_eq_s_.resize(n_eq_s);
    lb_s_.resize(n_s);
    ub_s_.resize(n_s);
    d_s_.resize(n_s);
    A_none_.resize(0, n_s);
    b_none_.resize(0);
    n_ = n;
    m_ = m;
    n_eq_ = n_eq;
    n_full_ = n_full;
    n_eq_full_ = n_eq_full;
    n_s_ = n_s;
    n_eq_s_ = n_eq_s;
  }
  if (warm_linear_.capacity() < static_cast<size_t>(m) + 2 * static_cast<size_t>(n)) {
    warm_linear_.reserve(m + 2 * n);
    warm_nonlinear_.reserve(m + 2 * n);
  }
  if (J_.rows() < m || J_.cols() < n_full) {
    J_.setZero(std::max<Eigen::Index>(J_.rows(), m), std::max<Eigen::Index>(J_.cols(), n_full));
    last_row_ptr_.clear();
    last_col_index_.clear();
  }
  // clear the previous sparsity pattern, remember the new one
  for (size_t i = 0; i + 1 < last_row_ptr_.size(); ++i) {
    for (int k = last_row_ptr_[i]; k < last_row_ptr_[i + 1]; ++k) J_(i, last_col_index_[k]) = 0.0;
  }
  linear_rows_ = true;
  for (int i = 0; i < m && linear_rows_; ++i) linear_rows_ = p.row_linear(i);
  last_row_ptr_ = p.row_ptr();
  last_col_index_ = p.col_index();
  jac_.resize(p.jacobian_nnz());
  // the QP reads only the pattern's entries of J (coupled columns), not all m x n
  if (n_s == 0) {
    s.qp.SetInequalitySparsity(last_row_ptr_, last_col_index_);
  } else {
    qp_row_ptr_.resize(m + 1);
    qp_col_index_.resize(p.jacobian_nnz());
    int nnz = 0;
    qp_row_ptr_[0] = 0;
    for (int i = 0; i < m; ++i) {
      for (int k = last_row_ptr_[i]; k < last_row_ptr_[i + 1]; ++k) {
        if (last_col_index_[k] < n) qp_col_index_[nnz++] = last_col_index_[k];
      }
      qp_row_ptr_[i + 1] = nnz;
    }
    qp_col_index_.resize(nnz);
    s.qp.SetInequalitySparsity(qp_row_ptr_, qp_col_index_);
  }
}

void SqpSolver::SubtractJacobianTransposeProduct(const MotionProblem& p, const Eigen::VectorXd& y,
                                                 Eigen::VectorXd* out) const {
  const std::vector<int>& row_ptr = p.row_ptr();
  const std::vector<int>& col = p.col_index();
  for (int i = 0; i < m_; ++i) {
    if (y[i] == 0.0) continue;  // inactive rows (most of them)
    for (int k = row_ptr[i]; k < row_ptr[i + 1]; ++k) {
      if (col[k] < n_) (*out)[col[k]] -= jac_[k] * y[i];
    }
  }
}

void SqpSolver::SetWarmStartActiveSet(const std::vector<int>& ids) {
  explicit_warm_ = ids;
  explicit_warm_pending_ = true;
}

void SqpSolver::ClearWarmStartActiveSet() {
  explicit_warm_.clear();
  explicit_warm_pending_ = true;
}

void SqpSolver::ScatterJacobian(const MotionProblem& p) {
  const std::vector<int>& row_ptr = p.row_ptr();
  const std::vector<int>& col = p.col_index();
  for (int i = 0; i < m_; ++i) {
    for (int k = row_ptr[i]; k < row_ptr[i + 1]; ++k) J_(i, col[k]) = jac_[k];
  }
}

void SqpSolver::OrderWarmStart(const MotionProblem& p, qp::DenseQpSolver& qp) {
  warm_linear_.clear();
  warm_nonlinear_.clear();
  for (const int id : qp.active_set()) {
    if (id >= m_ || p.row_linear(id)) {
      warm_linear_.push_back(id);
    } else {
      warm_nonlinear_.push_back(id);
    }
  }
  warm_linear_.insert(warm_linear_.end(), warm_nonlinear_.begin(), warm_nonlinear_.end());
  qp.SetWarmStart(warm_linear_);
}

double SqpSolver::EqualityL1(const MotionProblem& p, const Eigen::VectorXd& x) {
  if (n_eq_full_ == 0) return 0.0;
  eq_work_.noalias() = p.equality_matrix() * x;
  eq_work_ -= p.equality_rhs();
  return eq_work_.lpNorm<1>();
}

double SqpSolver::Merit(const MotionProblem& p, const Eigen::VectorXd& x, const Eigen::VectorXd& h, double mu) {
  double viol = 0.0;
  for (int i = 0; i < h.size(); ++i) viol += std::max(0.0, -h[i]);
  viol += EqualityL1(p, x);
  for (int i = 0; i < x.size(); ++i) {
    viol += std::max(0.0, p.lower_bounds()[i] - x[i]) + std::max(0.0, x[i] - p.upper_bounds()[i]);
  }
  return p.Objective(x, &kkt_) + mu * viol;
}

SolveStatus SqpSolver::FinishEarly(const MotionProblem& p, SolveStatus status, SolveResult* result) {
  if (result->x.size() != n_full_) result->x.resize(n_full_);
  result->x = x_;
  p.EvaluateConstraints(x_, &h_, nullptr);
  result->max_violation = p.MaxViolation(x_, h_, &eq_work_);
  result->feasible = result->max_violation <= settings_.constraint_tolerance;
  result->objective = p.Objective(x_, &kkt_);
  result->status = status;
  result->iterations = 0;
  result->qp_iterations = 0;
  result->solve_time = 0.0;
  return status;
}

SolveStatus SqpSolver::Solve(const MotionProblem& p, const Eigen::VectorXd& x0, SolveResult* result) {
  using Clock = std::chrono::steady_clock;
  const auto start = Clock::now();
  auto elapsed = [&] { return std::chrono::duration<double>(Clock::now() - start).count(); };
  x_ = x0;
  Slot& slot = slots_[current_];
  qp::DenseQpSolver& qp = slot.qp;
  PrepareFirstQp(p, slot);
  if (n_s_ > 0 && !SolveSeparableBlock(p, slot)) {
    return FinishEarly(p, SolveStatus::kQpFailed, result);
  }
  double mu = 1.0;
  bool have_feasible = false, have_multipliers = false;
  SolveStatus status = SolveStatus::kIterationLimit;
  result->iterations = 0;
  result->qp_iterations = 0;
  result->kkt_residual = INFINITY;
  bool exact_step = false;
  int it = 0;
  for (; it < settings_.max_iterations; ++it) {
    // linearisation at x
    p.EvaluateConstraints(x_, &h_, &jac_, true);
    ScatterJacobian(p);
    p.ObjectiveGradient(x_, &grad_);
    const double viol = p.MaxViolation(x_, h_, &eq_work_);
    const bool feasible = viol <= settings_.constraint_tolerance;
    if (feasible) {
      x_feasible_ = x_;
      have_feasible = true;
    }
    if (have_multipliers) {
      // grad L = grad f - J' y_in - A_eq' y_eq - z
      kkt_ = grad_;
      result->kkt_residual = KktResidual(p, qp);
      if (feasible && result->kkt_residual <= settings_.kkt_tolerance) {
        status = SolveStatus::kConverged;
        break;
      }
    }
    if (elapsed() > settings_.max_time) {
      status = SolveStatus::kTimeLimit;
      break;
    }
    if (settings_.constraint_hessian && have_multipliers) FactorizeLagrangianHessian(p, slot);
    // QP subproblem in the step d
    const qp::QpStatus qs = SolveQpStep(p, qp);
    result->qp_iterations += qp.iterations();
    if (qs != qp::QpStatus::kOptimal) {
      status = SolveStatus::kQpFailed;
      break;
    }
    have_multipliers = true;
    slot.has_active_set = true;
    OrderWarmStart(p, qp);  // next iteration starts from this active set
    const double step_norm = step_.lpNorm<Eigen::Infinity>();
    if (feasible && step_norm <= settings_.step_tolerance * (1.0 + x_.lpNorm<Eigen::Infinity>())) {
      x_ += step_;
      status = SolveStatus::kConverged;
      ++it;
      break;
    }
    if (linear_rows_ && !settings_.constraint_hessian) {
      // every constraint is linear and f quadratic: the QP is the problem itself, its
      // step lands on the optimum (no line search, no second linearisation). KKT
      // residual at x + d with the QP multipliers: grad f(x) + H d - J' y - A' y_eq - z.
      x_ += step_;
      p.HessianProduct(step_, &kkt_);  // (step_ is zero on the separable block)
      kkt_.head(n_) += grad_.head(n_);
      result->kkt_residual = KktResidual(p, qp);
      exact_step = true;
      status = SolveStatus::kConverged;
      ++it;
      break;
    }
    // penalty parameter and line search on the L1 merit function
    mu = PenaltyParameter(qp, mu);
    if (!LineSearch(p, mu)) {
      // no merit decrease possible from a feasible point whose step is tiny: optimal to
      // the precision of the merit function
      if (feasible && step_norm <= 1e3 * settings_.step_tolerance * (1.0 + x_.lpNorm<Eigen::Infinity>())) {
        status = SolveStatus::kConverged;
        ++it;
        break;
      }
      status = SolveStatus::kLineSearchFailed;
      ++it;
      break;
    }
    x_ = x_trial_;
  }
  // result: the final iterate if feasible, else the last feasible one (with linear rows
  // and the exact step, h(x + d) = h(x) + J d from the linearisation's CSR values)
  if (exact_step) {
    AddLinearizedStep(p);
  } else {
    p.EvaluateConstraints(x_, &h_, nullptr);
  }
  double viol = p.MaxViolation(x_, h_, &eq_work_);
  if (viol > settings_.constraint_tolerance && exact_step) status = SolveStatus::kQpFailed;
  if (viol > settings_.constraint_tolerance && have_feasible) {
    x_ = x_feasible_;
    p.EvaluateConstraints(x_, &h_, nullptr);
    viol = p.MaxViolation(x_, h_, &eq_work_);
  }
  if (result->x.size() != n_full_) result->x.resize(n_full_);
  result->x = x_;
  result->status = status;
  result->iterations = it;
  result->objective = p.Objective(x_, &kkt_);
  result->max_violation = viol;
  result->feasible = viol <= settings_.constraint_tolerance;
  result->solve_time = elapsed();
  return status;
}

void SqpSolver::PrepareFirstQp(const MotionProblem& p, Slot& slot) {
  qp::DenseQpSolver& qp = slot.qp;
  if (slot.hessian_modified) {  // undo the constraint-Hessian modification of earlier solves
    slot.factorized = qp.FactorizeHessian(slot.H, hessian_blocks_);
    slot.hessian_modified = false;
  }
  if (explicit_warm_pending_) {
    warm_linear_.clear();
    for (const int id : explicit_warm_) {
      if (id >= 0 && id < m_ + 2 * n_) warm_linear_.push_back(id);
    }
    qp.SetWarmStart(warm_linear_);
    explicit_warm_pending_ = false;
  } else if (slot.has_active_set && last_solved_slot_ == current_) {
    OrderWarmStart(p, qp);
  } else {
    qp.SetWarmStart({});  // an empty request: the QP's own previous set is not used either
  }
  last_solved_slot_ = current_;
}

bool SqpSolver::SolveSeparableBlock(const MotionProblem& p, Slot& slot) {
  if (!slot.separable_factorized) return false;
  p.ObjectiveGradient(x_, &grad_);
  g_s_ = grad_.tail(n_s_);
  const auto A_eq_s = p.equality_matrix().bottomRightCorner(n_eq_s_, n_s_);
  b_eq_s_ = p.equality_rhs().tail(n_eq_s_);
  b_eq_s_.noalias() -= A_eq_s * x_.tail(n_s_);
  lb_s_ = p.lower_bounds().tail(n_s_) - x_.tail(n_s_);
  ub_s_ = p.upper_bounds().tail(n_s_) - x_.tail(n_s_);
  const qp::QpStatus qs = slot.qp_separable.Solve(g_s_, A_eq_s, b_eq_s_, A_none_, b_none_, lb_s_, ub_s_, d_s_);
  if (qs != qp::QpStatus::kOptimal) return false;
  x_.tail(n_s_) += d_s_;
  return true;
}

double SqpSolver::KktResidual(const MotionProblem& p, const qp::DenseQpSolver& qp) {
  const auto A_eq_c = p.equality_matrix().topLeftCorner(n_eq_, n_);
  // (the separable block is optimal by construction: its rows are not checked)
  auto kkt = kkt_.head(n_);
  SubtractJacobianTransposeProduct(p, qp.inequality_multipliers(), &kkt_);
  if (n_eq_ > 0) kkt.noalias() -= A_eq_c.transpose() * qp.equality_multipliers();
  kkt -= qp.bound_multipliers();
  return kkt.lpNorm<Eigen::Infinity>();
}

void SqpSolver::FactorizeLagrangianHessian(const MotionProblem& p, Slot& slot) {
  qp::DenseQpSolver& qp = slot.qp;
  // Hess L = Q - sum y_i Hess h_i (h >= 0 rows, y >= 0); shifted until convex
  H_constraint_.setZero();
  neg_lambda_ = -qp.inequality_multipliers();
  p.AddConstraintHessian(x_, neg_lambda_, &H_constraint_);
  slot.H_modified = slot.H + H_constraint_.topLeftCorner(n_, n_);
  slot.hessian_modified = true;
  double shift = 0.0;
  while (!qp.FactorizeHessian(slot.H_modified)) {
    const double add = shift == 0.0 ? 1e-6 * (1.0 + slot.H.diagonal().maxCoeff()) : shift;
    slot.H_modified.diagonal().array() += add;
    shift = 2.0 * add;
    if (shift > 1e12) break;
  }
}

qp::QpStatus SqpSolver::SolveQpStep(const MotionProblem& p, qp::DenseQpSolver& qp) {
  const auto J = J_.topLeftCorner(m_, n_);  // coupled columns only
  const auto A_eq_c = p.equality_matrix().topLeftCorner(n_eq_, n_);
  const Eigen::MatrixXd& A_eq = p.equality_matrix();
  b_eq_ = p.equality_rhs();
  if (n_eq_full_ > 0) b_eq_.noalias() -= A_eq * x_;
  b_in_ = -h_;
  lb_ = p.lower_bounds().head(n_) - x_.head(n_);
  ub_ = p.upper_bounds().head(n_) - x_.head(n_);
  const qp::QpStatus qs = qp.Solve(grad_.head(n_), A_eq_c, b_eq_.head(n_eq_), J, b_in_, lb_, ub_, step_c_);
  step_.head(n_) = step_c_;
  step_.tail(n_s_).setZero();
  return qs;
}

double SqpSolver::PenaltyParameter(const qp::DenseQpSolver& qp, double mu) const {
  double ymax = qp.inequality_multipliers().size() > 0 ? qp.inequality_multipliers().lpNorm<Eigen::Infinity>() : 0.0;
  if (n_eq_ > 0) ymax = std::max(ymax, qp.equality_multipliers().lpNorm<Eigen::Infinity>());
  ymax = std::max(ymax, qp.bound_multipliers().lpNorm<Eigen::Infinity>());
  return std::max(mu, settings_.penalty_factor * ymax);
}

bool SqpSolver::LineSearch(const MotionProblem& p, double mu) {
  const double phi0 = Merit(p, x_, h_, mu);
  double viol1 = 0.0;
  for (int i = 0; i < m_; ++i) viol1 += std::max(0.0, -h_[i]);
  viol1 += EqualityL1(p, x_);
  const double dphi = grad_.dot(step_) - mu * viol1;  // directional derivative bound
  double alpha = 1.0;
  while (alpha >= settings_.min_step) {
    x_trial_ = x_ + alpha * step_;
    p.EvaluateConstraints(x_trial_, &h_trial_, nullptr);
    // a round-off allowance: near the optimum the decrease is below double precision
    const double noise = 1e-12 * (1.0 + std::abs(phi0));
    if (Merit(p, x_trial_, h_trial_, mu) <= phi0 + settings_.armijo * alpha * std::min(dphi, 0.0) + noise) {
      return true;
    }
    alpha *= settings_.backtrack;
  }
  return false;
}

void SqpSolver::AddLinearizedStep(const MotionProblem& p) {
  const std::vector<int>& row_ptr = p.row_ptr();
  const std::vector<int>& col = p.col_index();
  for (int i = 0; i < m_; ++i) {
    double v = h_[i];
    for (int k = row_ptr[i]; k < row_ptr[i + 1]; ++k) v += jac_[k] * step_[col[k]];
    h_[i] = v;
  }
}

}  // namespace stride::motion
