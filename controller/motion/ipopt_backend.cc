#include "motion/ipopt_backend.h"

#include <IpIpoptApplication.hpp>
#include <IpSolveStatistics.hpp>
#include <IpTNLP.hpp>
#include <chrono>
#include <vector>

namespace stride::motion {
namespace {

using Ipopt::Index;
using Ipopt::Number;

class MotionTnlp : public Ipopt::TNLP {
 public:
  MotionTnlp(const MotionProblem& p, const Eigen::VectorXd& x0, bool exact_hessian)
      : p_(p), x0_(x0), exact_(exact_hessian) {
    const Eigen::MatrixXd& A = p.equality_matrix();
    for (int i = 0; i < A.rows(); ++i) {
      for (int j = 0; j < A.cols(); ++j) {
        if (A(i, j) != 0.0) eq_entries_.push_back({i, j});
      }
    }
    h_.resize(p.num_inequalities());
    jac_.resize(p.jacobian_nnz());
  }

  bool get_nlp_info(Index& n, Index& m, Index& nnz_jac_g, Index& nnz_h_lag, IndexStyleEnum& index_style) override {
    n = p_.num_variables();
    m = p_.num_equalities() + p_.num_inequalities();
    nnz_jac_g = static_cast<Index>(eq_entries_.size()) + p_.jacobian_nnz();
    nnz_h_lag = exact_ ? n * (n + 1) / 2 : 0;
    index_style = C_STYLE;
    return true;
  }

  bool get_bounds_info(Index n, Number* x_l, Number* x_u, Index m, Number* g_l, Number* g_u) override {
    for (Index i = 0; i < n; ++i) {
      x_l[i] = std::isfinite(p_.lower_bounds()[i]) ? p_.lower_bounds()[i] : -2e19;
      x_u[i] = std::isfinite(p_.upper_bounds()[i]) ? p_.upper_bounds()[i] : 2e19;
    }
    const int ne = p_.num_equalities();
    for (int i = 0; i < ne; ++i) g_l[i] = g_u[i] = p_.equality_rhs()[i];
    for (Index i = ne; i < m; ++i) {
      g_l[i] = 0.0;
      g_u[i] = 2e19;
    }
    return true;
  }

  bool get_starting_point(Index n, bool init_x, Number* x, bool, Number*, Number*, Index, bool, Number*) override {
    if (init_x) Eigen::Map<Eigen::VectorXd>(x, n) = x0_;
    return true;
  }

  bool eval_f(Index n, const Number* x, bool, Number& f) override {
    f = p_.Objective(Eigen::Map<const Eigen::VectorXd>(x, n));
    return true;
  }

  bool eval_grad_f(Index n, const Number* x, bool, Number* g) override {
    Eigen::VectorXd grad(n);
    p_.ObjectiveGradient(Eigen::Map<const Eigen::VectorXd>(x, n), &grad);
    Eigen::Map<Eigen::VectorXd>(g, n) = grad;
    return true;
  }

  bool eval_g(Index n, const Number* x, bool, Index, Number* g) override {
    const Eigen::VectorXd xv = Eigen::Map<const Eigen::VectorXd>(x, n);
    const int ne = p_.num_equalities();
    if (ne > 0) Eigen::Map<Eigen::VectorXd>(g, ne) = p_.equality_matrix() * xv;
    p_.EvaluateConstraints(xv, &h_, nullptr);
    Eigen::Map<Eigen::VectorXd>(g + ne, p_.num_inequalities()) = h_;
    return true;
  }

  bool eval_jac_g(Index n, const Number* x, bool, Index, Index, Index* iRow, Index* jCol, Number* values) override {
    const int ne = p_.num_equalities();
    const int ni = static_cast<int>(eq_entries_.size());
    if (values == nullptr) {
      for (int k = 0; k < ni; ++k) {
        iRow[k] = eq_entries_[k].first;
        jCol[k] = eq_entries_[k].second;
      }
      for (int i = 0; i < p_.num_inequalities(); ++i) {
        for (int q = p_.row_ptr()[i]; q < p_.row_ptr()[i + 1]; ++q) {
          iRow[ni + q] = ne + i;
          jCol[ni + q] = p_.col_index()[q];
        }
      }
      return true;
    }
    for (int k = 0; k < ni; ++k) {
      values[k] = p_.equality_matrix()(eq_entries_[k].first, eq_entries_[k].second);
    }
    const Eigen::VectorXd xv = Eigen::Map<const Eigen::VectorXd>(x, n);
    p_.EvaluateConstraints(xv, &h_, &jac_, true);
    for (int q = 0; q < p_.jacobian_nnz(); ++q) values[ni + q] = jac_[q];
    return true;
  }

  bool eval_h(Index n, const Number* x, bool, Number obj_factor, Index, const Number* lambda, bool, Index, Index* iRow,
              Index* jCol, Number* values) override {
    if (values == nullptr) {
      Index k = 0;
      for (Index i = 0; i < n; ++i) {
        for (Index j = 0; j <= i; ++j, ++k) {
          iRow[k] = i;
          jCol[k] = j;
        }
      }
      return true;
    }
    // Ipopt's Lagrangian is obj_factor f + lambda' g
    Eigen::MatrixXd H = obj_factor * p_.hessian();
    const Eigen::VectorXd xv = Eigen::Map<const Eigen::VectorXd>(x, n);
    const Eigen::VectorXd lam = Eigen::Map<const Eigen::VectorXd>(lambda + p_.num_equalities(), p_.num_inequalities());
    p_.AddConstraintHessian(xv, lam, &H);
    Index k = 0;
    for (Index i = 0; i < n; ++i) {
      for (Index j = 0; j <= i; ++j, ++k) values[k] = H(i, j);
    }
    return true;
  }

  void finalize_solution(Ipopt::SolverReturn, Index n, const Number* x, const Number*, const Number*, Index,
                         const Number*, const Number*, Number, const Ipopt::IpoptData*,
                         Ipopt::IpoptCalculatedQuantities*) override {
    x_final_ = Eigen::Map<const Eigen::VectorXd>(x, n);
  }

  Eigen::VectorXd x_final_;

 private:
  const MotionProblem& p_;
  Eigen::VectorXd x0_;
  bool exact_;
  std::vector<std::pair<int, int>> eq_entries_;
  Eigen::VectorXd h_, jac_;
};

}  // namespace

SolveStatus SolveWithIpopt(const MotionProblem& problem, const Eigen::VectorXd& x0, const IpoptSettings& settings,
                           SolveResult* result) {
  const auto start = std::chrono::steady_clock::now();
  Ipopt::SmartPtr<MotionTnlp> nlp = new MotionTnlp(problem, x0, !settings.limited_memory_hessian);
  Ipopt::SmartPtr<Ipopt::IpoptApplication> app = IpoptApplicationFactory();
  app->Options()->SetIntegerValue("print_level", settings.print_level);
  app->Options()->SetStringValue("sb", "yes");
  app->Options()->SetNumericValue("tol", settings.tolerance);
  app->Options()->SetNumericValue("constr_viol_tol", settings.constraint_tolerance);
  app->Options()->SetIntegerValue("max_iter", settings.max_iterations);
  app->Options()->SetNumericValue("max_cpu_time", settings.max_cpu_time);
  app->Options()->SetStringValue("hessian_approximation", settings.limited_memory_hessian ? "limited-memory" : "exact");
  app->Options()->SetStringValue("mu_strategy", "adaptive");
  if (app->Initialize() != Ipopt::Solve_Succeeded) {
    result->status = SolveStatus::kIpoptFailed;
    return result->status;
  }
  const Ipopt::ApplicationReturnStatus s = app->OptimizeTNLP(nlp);
  result->x = nlp->x_final_.size() == x0.size() ? nlp->x_final_ : x0;
  Eigen::VectorXd h(problem.num_inequalities());
  problem.EvaluateConstraints(result->x, &h, nullptr);
  result->objective = problem.Objective(result->x);
  result->max_violation = problem.MaxViolation(result->x, h);
  result->feasible = result->max_violation <= 1e-6;
  result->iterations = IsValid(app->Statistics()) ? app->Statistics()->IterationCount() : -1;
  result->qp_iterations = 0;
  result->status = (s == Ipopt::Solve_Succeeded || s == Ipopt::Solved_To_Acceptable_Level) ? SolveStatus::kConverged
                                                                                           : SolveStatus::kIpoptFailed;
  result->solve_time = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return result->status;
}

}  // namespace stride::motion
