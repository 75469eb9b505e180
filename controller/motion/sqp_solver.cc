#include "motion/sqp_solver.h"

#include <Eigen/Dense>
#include <algorithm>
#include <chrono>
#include <cmath>

namespace stride::motion {

const char* ToString(SolveStatus status) {
  switch (status) {
    case SolveStatus::kConverged:
      return "converged";
    case SolveStatus::kIterationLimit:
      return "iteration-limit";
    case SolveStatus::kTimeLimit:
      return "time-limit";
    case SolveStatus::kLineSearchFailed:
      return "line-search-failed";
    case SolveStatus::kQpFailed:
      return "qp-failed";
    case SolveStatus::kIpoptFailed:
      return "ipopt-failed";
  }
  return "unknown";
}

void SqpSolver::Configure(const MotionProblem& p, const SqpSettings& settings) {
  settings_ = settings;
  const int n = p.num_variables(), m = p.num_inequalities(), n_eq = p.num_equalities();
  Eigen::MatrixXd H = p.hessian();
  H.diagonal().array() += settings.hessian_regularization;
  hessian_reused_ = n == n_ && m == m_ && n_eq == n_eq_ && H_.rows() == n && H == H_ &&
                    qp_.hessian_factorized() && !settings.constraint_hessian;
  if (n != n_ || m != m_ || n_eq != n_eq_) {
    qp::QpSettings qs;
    qs.warm_start_from_previous = true;
    qp_.Configure(n, n_eq, m, qs);
    J_.setZero(m, n);
    h_.resize(m);
    h_trial_.resize(m);
    jac_.resize(p.jacobian_nnz());
    grad_.resize(n);
    step_.resize(n);
    x_.resize(n);
    x_trial_.resize(n);
    b_eq_.resize(n_eq);
    b_in_.resize(m);
    lb_.resize(n);
    ub_.resize(n);
    x_feasible_.resize(n);
    kkt_.resize(n);
    n_ = n;
    m_ = m;
    n_eq_ = n_eq;
  } else {
    J_.setZero();
    jac_.resize(p.jacobian_nnz());
  }
  if (!hessian_reused_) {
    H_ = H;
    qp_.FactorizeHessian(H_);
  }
  qp_.ClearWarmStart();
}

double SqpSolver::Merit(const MotionProblem& p, const Eigen::VectorXd& x,
                        const Eigen::VectorXd& h, double mu) const {
  double viol = 0.0;
  for (int i = 0; i < h.size(); ++i) viol += std::max(0.0, -h[i]);
  if (n_eq_ > 0) viol += (p.equality_matrix() * x - p.equality_rhs()).lpNorm<1>();
  for (int i = 0; i < x.size(); ++i) {
    viol += std::max(0.0, p.lower_bounds()[i] - x[i]) + std::max(0.0, x[i] - p.upper_bounds()[i]);
  }
  return p.Objective(x) + mu * viol;
}

SolveStatus SqpSolver::Solve(const MotionProblem& p, const Eigen::VectorXd& x0,
                             SolveResult* result) {
  using Clock = std::chrono::steady_clock;
  const auto start = Clock::now();
  auto elapsed = [&] { return std::chrono::duration<double>(Clock::now() - start).count(); };
  x_ = x0;
  if (settings_.constraint_hessian) qp_.FactorizeHessian(H_);  // undo earlier modifications
  double mu = 1.0;
  bool have_feasible = false, have_multipliers = false;
  SolveStatus status = SolveStatus::kIterationLimit;
  result->iterations = 0;
  result->qp_iterations = 0;
  result->kkt_residual = INFINITY;
  const Eigen::MatrixXd& A_eq = p.equality_matrix();
  int it = 0;
  for (; it < settings_.max_iterations; ++it) {
    // linearisation at x
    p.EvaluateConstraints(x_, &h_, &jac_, true);
    p.ScatterJacobian(jac_, &J_);
    p.ObjectiveGradient(x_, &grad_);
    const double viol = p.MaxViolation(x_, h_);
    const bool feasible = viol <= settings_.constraint_tolerance;
    if (feasible) {
      x_feasible_ = x_;
      have_feasible = true;
    }
    if (have_multipliers) {
      // grad L = grad f - J' y_in - A_eq' y_eq - z
      kkt_ = grad_;
      kkt_.noalias() -= J_.transpose() * qp_.inequality_multipliers();
      if (n_eq_ > 0) kkt_.noalias() -= A_eq.transpose() * qp_.equality_multipliers();
      kkt_ -= qp_.bound_multipliers();
      result->kkt_residual = kkt_.lpNorm<Eigen::Infinity>();
      if (feasible && result->kkt_residual <= settings_.kkt_tolerance) {
        status = SolveStatus::kConverged;
        break;
      }
    }
    if (elapsed() > settings_.max_time) {
      status = SolveStatus::kTimeLimit;
      break;
    }
    if (settings_.constraint_hessian && have_multipliers) {
      H_factored_ = H_;
      p.AddConstraintHessian(x_, -qp_.inequality_multipliers(), &H_factored_);
      double shift = 0.0;
      while (!qp_.FactorizeHessian(H_factored_)) {
        const double add = shift == 0.0 ? 1e-6 * (1.0 + H_.diagonal().maxCoeff()) : shift;
        H_factored_.diagonal().array() += add;
        shift = 2.0 * add;
        if (shift > 1e12) break;
      }
    }
    // QP subproblem in the step d
    b_eq_ = p.equality_rhs();
    if (n_eq_ > 0) b_eq_.noalias() -= A_eq * x_;
    b_in_ = -h_;
    lb_ = p.lower_bounds() - x_;
    ub_ = p.upper_bounds() - x_;
    const qp::QpStatus qs = qp_.Solve(grad_, A_eq, b_eq_, J_, b_in_, lb_, ub_, step_);
    result->qp_iterations += qp_.iterations();
    if (qs != qp::QpStatus::kOptimal) {
      status = SolveStatus::kQpFailed;
      break;
    }
    have_multipliers = true;
    const double step_norm = step_.lpNorm<Eigen::Infinity>();
    if (feasible && step_norm <= settings_.step_tolerance * (1.0 + x_.lpNorm<Eigen::Infinity>())) {
      x_ += step_;
      status = SolveStatus::kConverged;
      ++it;
      break;
    }
    // penalty parameter and line search on the L1 merit function
    double ymax = qp_.inequality_multipliers().size() > 0
                      ? qp_.inequality_multipliers().lpNorm<Eigen::Infinity>()
                      : 0.0;
    if (n_eq_ > 0) ymax = std::max(ymax, qp_.equality_multipliers().lpNorm<Eigen::Infinity>());
    ymax = std::max(ymax, qp_.bound_multipliers().lpNorm<Eigen::Infinity>());
    mu = std::max(mu, settings_.penalty_factor * ymax);
    const double phi0 = Merit(p, x_, h_, mu);
    double viol1 = 0.0;
    for (int i = 0; i < m_; ++i) viol1 += std::max(0.0, -h_[i]);
    if (n_eq_ > 0) viol1 += (A_eq * x_ - p.equality_rhs()).lpNorm<1>();
    const double dphi = grad_.dot(step_) - mu * viol1;  // directional derivative bound
    double alpha = 1.0;
    bool accepted = false;
    while (alpha >= settings_.min_step) {
      x_trial_ = x_ + alpha * step_;
      p.EvaluateConstraints(x_trial_, &h_trial_, nullptr);
      // a round-off allowance: near the optimum the decrease is below double precision
      const double noise = 1e-12 * (1.0 + std::abs(phi0));
      if (Merit(p, x_trial_, h_trial_, mu) <=
          phi0 + settings_.armijo * alpha * std::min(dphi, 0.0) + noise) {
        accepted = true;
        break;
      }
      alpha *= settings_.backtrack;
    }
    if (!accepted) {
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
  // result: the final iterate if feasible, else the last feasible one
  p.EvaluateConstraints(x_, &h_, nullptr);
  double viol = p.MaxViolation(x_, h_);
  if (viol > settings_.constraint_tolerance && have_feasible) {
    x_ = x_feasible_;
    p.EvaluateConstraints(x_, &h_, nullptr);
    viol = p.MaxViolation(x_, h_);
  }
  if (result->x.size() != n_) result->x.resize(n_);
  result->x = x_;
  result->status = status;
  result->iterations = it;
  result->objective = p.Objective(x_);
  result->max_violation = viol;
  result->feasible = viol <= settings_.constraint_tolerance;
  result->solve_time = elapsed();
  return status;
}

}  // namespace stride::motion
