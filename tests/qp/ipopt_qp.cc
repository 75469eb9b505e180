#include "ipopt_qp.h"

#include <IpIpoptApplication.hpp>
#include <IpSolveStatistics.hpp>
#include <IpTNLP.hpp>
#include <algorithm>
#include <cmath>

namespace stride::qp::testing {
namespace {

constexpr double kIpoptInf = 2e19;  // Ipopt's default nlp_upper_bound_inf is 1e19

class QpTnlp : public Ipopt::TNLP {
 public:
  explicit QpTnlp(const QpData& qp) : qp_(qp) {}

  bool get_nlp_info(Ipopt::Index& n, Ipopt::Index& m, Ipopt::Index& nnz_jac, Ipopt::Index& nnz_h,
                    IndexStyleEnum& style) override {
    n = qp_.n();
    m = static_cast<int>(qp_.b_eq.size() + qp_.b_in.size());
    nnz_jac = m * n;
    nnz_h = n * (n + 1) / 2;
    style = C_STYLE;
    return true;
  }

  bool get_bounds_info(Ipopt::Index n, Ipopt::Number* x_l, Ipopt::Number* x_u, Ipopt::Index, Ipopt::Number* g_l,
                       Ipopt::Number* g_u) override {
    const bool bounds = qp_.lb.size() == n;
    for (int i = 0; i < n; ++i) {
      x_l[i] = bounds && std::isfinite(qp_.lb(i)) ? qp_.lb(i) : -kIpoptInf;
      x_u[i] = bounds && std::isfinite(qp_.ub(i)) ? qp_.ub(i) : kIpoptInf;
    }
    const int n_eq = static_cast<int>(qp_.b_eq.size());
    for (int k = 0; k < n_eq; ++k) g_l[k] = g_u[k] = qp_.b_eq(k);
    for (int j = 0; j < qp_.b_in.size(); ++j) {
      g_l[n_eq + j] = std::isfinite(qp_.b_in(j)) ? qp_.b_in(j) : -kIpoptInf;
      g_u[n_eq + j] = kIpoptInf;
    }
    return true;
  }

  bool get_starting_point(Ipopt::Index n, bool, Ipopt::Number* x, bool, Ipopt::Number*, Ipopt::Number*, Ipopt::Index,
                          bool, Ipopt::Number*) override {
    std::fill(x, x + n, 0.0);
    return true;
  }

  bool eval_f(Ipopt::Index n, const Ipopt::Number* x, bool, Ipopt::Number& f) override {
    f = Objective(qp_, Eigen::Map<const Eigen::VectorXd>(x, n));
    return true;
  }

  bool eval_grad_f(Ipopt::Index n, const Ipopt::Number* x, bool, Ipopt::Number* grad) override {
    Eigen::Map<Eigen::VectorXd>(grad, n) = qp_.H * Eigen::Map<const Eigen::VectorXd>(x, n) + qp_.g;
    return true;
  }

  bool eval_g(Ipopt::Index n, const Ipopt::Number* x, bool, Ipopt::Index m, Ipopt::Number* g) override {
    const Eigen::Map<const Eigen::VectorXd> xv(x, n);
    const int n_eq = static_cast<int>(qp_.b_eq.size());
    Eigen::Map<Eigen::VectorXd> gv(g, m);
    if (n_eq > 0) gv.head(n_eq) = qp_.A_eq * xv;
    if (m > n_eq) gv.tail(m - n_eq) = qp_.A_in * xv;
    return true;
  }

  bool eval_jac_g(Ipopt::Index n, const Ipopt::Number*, bool, Ipopt::Index m, Ipopt::Index, Ipopt::Index* rows,
                  Ipopt::Index* cols, Ipopt::Number* values) override {
    const int n_eq = static_cast<int>(qp_.b_eq.size());
    int k = 0;
    for (int r = 0; r < m; ++r) {
      for (int c = 0; c < n; ++c, ++k) {
        if (values == nullptr) {
          rows[k] = r;
          cols[k] = c;
        } else {
          values[k] = r < n_eq ? qp_.A_eq(r, c) : qp_.A_in(r - n_eq, c);
        }
      }
    }
    return true;
  }

  bool eval_h(Ipopt::Index n, const Ipopt::Number*, bool, Ipopt::Number obj_factor, Ipopt::Index, const Ipopt::Number*,
              bool, Ipopt::Index, Ipopt::Index* rows, Ipopt::Index* cols, Ipopt::Number* values) override {
    // constraints are linear: the Lagrangian Hessian is obj_factor * H (lower triangle)
    int k = 0;
    for (int r = 0; r < n; ++r) {
      for (int c = 0; c <= r; ++c, ++k) {
        if (values == nullptr) {
          rows[k] = r;
          cols[k] = c;
        } else {
          values[k] = obj_factor * qp_.H(r, c);
        }
      }
    }
    return true;
  }

  void finalize_solution(Ipopt::SolverReturn, Ipopt::Index n, const Ipopt::Number* x, const Ipopt::Number*,
                         const Ipopt::Number*, Ipopt::Index, const Ipopt::Number*, const Ipopt::Number*,
                         Ipopt::Number obj_value, const Ipopt::IpoptData*, Ipopt::IpoptCalculatedQuantities*) override {
    x_ = Eigen::Map<const Eigen::VectorXd>(x, n);
    objective_ = obj_value;
  }

  Eigen::VectorXd x_;
  double objective_ = 0.0;

 private:
  const QpData& qp_;
};

}  // namespace

double Objective(const QpData& qp, const Eigen::VectorXd& x) { return 0.5 * x.dot(qp.H * x) + qp.g.dot(x); }

double MaxViolation(const QpData& qp, const Eigen::VectorXd& x) {
  double v = 0.0;
  if (qp.b_eq.size() > 0) v = std::max(v, (qp.A_eq * x - qp.b_eq).cwiseAbs().maxCoeff());
  if (qp.b_in.size() > 0) v = std::max(v, (qp.b_in - qp.A_in * x).maxCoeff());
  if (qp.lb.size() == x.size()) {
    v = std::max(v, (qp.lb - x).maxCoeff());
    v = std::max(v, (x - qp.ub).maxCoeff());
  }
  return v;
}

IpoptResult SolveWithIpopt(const QpData& qp, double tol) {
  Ipopt::SmartPtr<QpTnlp> nlp = new QpTnlp(qp);
  Ipopt::SmartPtr<Ipopt::IpoptApplication> app = IpoptApplicationFactory();
  app->Options()->SetIntegerValue("print_level", 0);
  app->Options()->SetStringValue("sb", "yes");
  app->Options()->SetNumericValue("tol", tol);
  app->Options()->SetNumericValue("constr_viol_tol", tol);
  app->Options()->SetNumericValue("bound_relax_factor", 0.0);
  app->Options()->SetIntegerValue("max_iter", 500);
  app->Options()->SetStringValue("hessian_constant", "yes");
  app->Options()->SetStringValue("jac_c_constant", "yes");
  app->Options()->SetStringValue("jac_d_constant", "yes");
  app->Options()->SetStringValue("mu_strategy", "adaptive");
  IpoptResult result;
  if (app->Initialize() != Ipopt::Solve_Succeeded) return result;
  const Ipopt::ApplicationReturnStatus status = app->OptimizeTNLP(nlp);
  result.status = static_cast<int>(status);
  result.success = status == Ipopt::Solve_Succeeded;
  result.x = nlp->x_;
  result.objective = nlp->objective_;
  if (Ipopt::IsValid(app->Statistics())) result.iterations = app->Statistics()->IterationCount();
  return result;
}

}  // namespace stride::qp::testing
