// Hierarchical (lexicographic) least-squares optimisation with inequalities, solved as a
// cascade of QPs on the dense Goldfarb-Idnani solver (thesis Sec 5.1, Table 5.1).
//
// Level p (p = 0 highest) holds an equality task and an inequality task on x in R^n:
//
//   equality task    minimise |A_p x - b_p|^2        (rows pre-scaled by sqrt(weight))
//   inequality task  D_p x <= f_p                    (f = +inf: row ignored)
//
// Level p is solved in the null space of the equality tasks of levels 0..p-1, with
// x = x*_{p-1} + Z_{p-1} z (Z orthonormal), over (z, v) with slacks v >= 0 on its own
// inequality rows:
//
//   min  1/2 |A_p (x* + Z z) - b_p|^2 + 1/2 |v|^2 + 1/2 eps (|z|^2 + |v|^2)
//   s.t. D_p (x* + Z z) - v <= f_p
//        D_q (x* + Z z)     <= f_q + v*_q + margin        for every q < p (slacks frozen)
//
// then x*_p = x* + Z z*, v*_p = max(0, D_p x*_p - f_p) and Z_p = Z_{p-1} null(A_p Z_{p-1})
// (rank-revealing QR). eps = max(regularization, relative_regularization max_i H_ii)
// keeps every Hessian strictly positive definite (needed by the dual method); its bias
// is removed by proximal refinement passes (refinement_iterations). A level
// whose only task is an inequality first tries v = 0 (n-variable QP, hard rows), which
// is the exact optimum whenever it is feasible, and falls back to the slack QP.
// Guarantees: a lower level never changes A_q x (q < p) beyond the rank tolerance, and
// never violates a higher level's inequalities beyond the frozen slack + margin.
//
// Lifecycle: Configure() allocates (sizes are capped at compile time, see kMax*);
// the caller then fills the task matrices returned by A()/b()/D()/f() (sizes fixed at
// Configure; unused equality rows must be zero, unused inequality rows f = +inf) and
// calls Solve(), which never allocates and never throws.
#pragma once

#include <Eigen/Core>
#include <Eigen/QR>
#include <span>
#include <vector>

#include "qp/dense_qp.h"

namespace stride::wbc {

inline constexpr int kMaxHoVariables = 36;
inline constexpr int kMaxHoEqualityRows = 36;  // per level

struct HoLevelLayout {
  int equality_rows = 0;    // rows of A_p, <= kMaxHoEqualityRows
  int inequality_rows = 0;  // rows of D_p
};

struct HoSettings {
  double regularization = 1e-8;           // absolute eps floor [units of H]
  double relative_regularization = 1e-9;  // eps >= this * max_i H_ii
  double rank_tolerance = 1e-9;           // QR pivot threshold, relative to the largest pivot
  double frozen_margin = 1e-8;            // relaxation of frozen rows, times the row norm
  // Proximal refinement: re-solve with g - eps z_k (same factorised Hessian, warm
  // active set) so the regulariser does not bias the solution; each pass shrinks the
  // bias along a direction of curvature s by eps / (s + eps).
  int refinement_iterations = 2;
  qp::QpSettings qp;  // for every level's QP
};

enum class HoLevelStatus {
  kSolved,           // optimum found, own inequalities hold without slack
  kSolvedWithSlack,  // optimum found, some own inequality relaxed (v* > 0)
  kNoFreedom,        // null space of the higher levels is empty: x unchanged
  kFailed,           // the QP failed; x unchanged, null space not reduced
};

const char* ToString(HoLevelStatus status);

struct HoLevelReport {
  HoLevelStatus status = HoLevelStatus::kFailed;
  qp::QpStatus qp_status = qp::QpStatus::kOptimal;
  int qp_iterations = 0;
  double equality_residual = 0.0;  // |A_p x - b_p| at the final x
  double max_slack = 0.0;          // max_i v*_i of the own inequality rows
  double max_violation = 0.0;      // max_i (D_p x - f_p)_i, >= 0, at the final x
  int null_space_dim = 0;          // dim of Z after this level
};

class HierarchicalQp {
 public:
  // Allocates everything. Throws std::invalid_argument on sizes beyond the caps.
  void Configure(int num_variables, std::span<const HoLevelLayout> levels, const HoSettings& settings = {});

  int num_levels() const { return static_cast<int>(levels_.size()); }
  int num_variables() const { return n_; }

  // Task data of level p, filled by the caller before Solve().
  Eigen::MatrixXd& A(int p) { return levels_[p].A; }
  Eigen::VectorXd& b(int p) { return levels_[p].b; }
  Eigen::MatrixXd& D(int p) { return levels_[p].D; }
  Eigen::VectorXd& f(int p) { return levels_[p].f; }
  const Eigen::MatrixXd& A(int p) const { return levels_[p].A; }
  const Eigen::VectorXd& b(int p) const { return levels_[p].b; }
  const Eigen::MatrixXd& D(int p) const { return levels_[p].D; }
  const Eigen::VectorXd& f(int p) const { return levels_[p].f; }
  // Variables fixed at zero by SetFreeVariables (0) or free (1).
  bool is_free(int i) const { return free_[i] != 0; }

  // Variables with free[i] == 0 are fixed at 0 (left out of the initial basis).
  // free.size() must be num_variables(). Does not allocate.
  void SetFreeVariables(std::span<const char> free);

  // Solves all levels in order. True when no level failed. Never allocates or throws.
  bool Solve();

  const Eigen::VectorXd& solution() const { return x_; }
  const HoLevelReport& report(int p) const { return levels_[p].report; }
  // Frozen slacks v*_p of level p (size inequality_rows).
  const Eigen::VectorXd& slack(int p) const { return levels_[p].v_star; }

 private:
  using BasisMatrix =
      Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::ColMajor, kMaxHoVariables, kMaxHoVariables>;
  using TaskMatrix =
      Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::ColMajor, kMaxHoEqualityRows, kMaxHoVariables>;
  using NullMatrix =
      Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::ColMajor, kMaxHoVariables, kMaxHoEqualityRows>;

  struct Level {
    int m = 0, k = 0;        // equality rows, own inequality rows
    int first_row = 0;       // offset of the own rows among the level's QP rows
    Eigen::MatrixXd A, D;    // m x n, k x n
    Eigen::VectorXd b, f;    // m, k
    Eigen::VectorXd v_star;  // k
    // QP in z only (n variables), rows = all inequality rows of levels 0..p
    qp::DenseQpSolver solver;
    Eigen::MatrixXd H, A_in;
    Eigen::VectorXd g, b_in, z, g_work;
    // QP in (z, v) (n + k variables)
    qp::DenseQpSolver slack_solver;
    Eigen::MatrixXd H_slack, A_in_slack;
    Eigen::VectorXd g_slack, z_slack, g_slack_work;
    HoLevelReport report;
  };

  void SolveLevel(int p);
  // Fills level p's inequality rows (z-part) and right-hand sides from x_, Z_.
  void BuildInequalities(int p);
  void ReduceNullSpace(const TaskMatrix& AZ);
  double Regularization(const Eigen::MatrixXd& H, int size) const;
  // Factorise H, solve, then refine (see HoSettings::refinement_iterations).
  qp::QpStatus SolveRefined(qp::DenseQpSolver& solver, const Eigen::MatrixXd& H, const Eigen::VectorXd& g,
                            Eigen::VectorXd& g_work, const Eigen::MatrixXd& A_in, const Eigen::VectorXd& b_in,
                            double eps, Eigen::VectorXd& z, int& iterations);

  int n_ = 0;
  int rank_ = 0;  // columns of Z_ in use (the rest are zero)
  HoSettings settings_;
  std::vector<Level> levels_;
  Eigen::VectorXd x_;
  BasisMatrix Z_, Z_next_;
  Eigen::Matrix<char, Eigen::Dynamic, 1, 0, kMaxHoVariables, 1> free_;
  TaskMatrix AZ_;
  Eigen::Matrix<double, kMaxHoEqualityRows, 1> residual_;
  NullMatrix NT_;
  Eigen::ColPivHouseholderQR<NullMatrix> qr_;
  BasisMatrix Q_;
  Eigen::VectorXd row_;  // n
};

}  // namespace stride::wbc
