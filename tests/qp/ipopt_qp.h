// Independent reference for the QP solver: the same QP handed to Ipopt (interior
// point, MUMPS) with the exact Hessian. Used only by tests and benchmarks.
#pragma once

#include <Eigen/Core>

namespace stride::qp::testing {

// min 1/2 x'Hx + g'x  s.t.  A_eq x = b_eq,  A_in x >= b_in,  lb <= x <= ub.
// Empty lb / ub mean "no bounds"; +-inf entries mean "no bound on that side".
struct QpData {
  Eigen::MatrixXd H;
  Eigen::VectorXd g;
  Eigen::MatrixXd A_eq;
  Eigen::VectorXd b_eq;
  Eigen::MatrixXd A_in;
  Eigen::VectorXd b_in;
  Eigen::VectorXd lb;
  Eigen::VectorXd ub;
  int n() const { return static_cast<int>(g.size()); }
};

struct IpoptResult {
  bool success = false;  // Ipopt returned Solve_Succeeded
  int status = 0;        // Ipopt ApplicationReturnStatus
  Eigen::VectorXd x;
  double objective = 0.0;
  int iterations = 0;
};

// tol: Ipopt's `tol` (and constr_viol_tol); bound_relax_factor is set to 0 so that
// the returned point satisfies the constraints themselves, not relaxed ones.
IpoptResult SolveWithIpopt(const QpData& qp, double tol = 1e-12);

// Max unscaled violation of all constraints of qp at x.
double MaxViolation(const QpData& qp, const Eigen::VectorXd& x);
double Objective(const QpData& qp, const Eigen::VectorXd& x);

}  // namespace stride::qp::testing
