// Dense convex QP solver: Goldfarb-Idnani dual active-set method.
//
// Problem (all quantities dense, x in R^n):
//
//   minimize    f(x) = 1/2 x' H x + g' x
//   subject to  A_eq x  = b_eq          (n_eq rows)
//               A_in x >= b_in          (n_ineq rows)
//               lb <= x <= ub           (optional simple bounds, per entry)
//
// H must be symmetric positive definite (strictly: the dual method starts from the
// unconstrained minimiser -H^{-1} g). Add a small regulariser to a semidefinite
// Hessian (e.g. in hierarchical QPs) before handing it over.
//
// Optimality (KKT) conditions returned at kOptimal, with the multiplier signs used by
// the accessors below:
//
//   H x + g = A_eq' y_eq + A_in' y_in + z,       y_in >= 0,
//   z_i >= 0 where x_i = lb_i is active, z_i <= 0 where x_i = ub_i is active, else 0,
//   y_in_j (A_in x - b_in)_j = 0.
//
// Lifecycle (style.md principle 2):
//   Configure()        sizes every workspace; allocates; may throw std::invalid_argument.
//   FactorizeHessian() Cholesky of H and H^{-1/2}-type basis L^{-T}; O(n^3), or
//                      O(sum_b s_b^3) for a block-diagonal H given its block sizes; kept
//                      for all following Solve() calls until H is factorised again.
//                      The equality part of the active-set factorisation is cached
//                      too: consecutive Solve() calls with the same A_eq (bitwise)
//                      skip its O(n^2 n_eq) cost; b_eq may change freely.
//   Solve()            never allocates (when inputs are plain Eigen::MatrixXd /
//                      VectorXd of the configured sizes, or blocks of them) and never
//                      throws; returns a QpStatus. When fewer than a quarter of A_in's
//                      entries are nonzero, Solve() works on a sparse copy of its rows
//                      (one O(n_ineq n) scan per Solve, or O(nnz) gathering with a
//                      pattern from SetInequalitySparsity(); the dual iterations then
//                      pay O(nnz) per row product).
//
// Inequality index space (used by active_set(), SetWarmStart(), inequality ids):
//   [0, n_ineq)            rows of A_in
//   [n_ineq, n_ineq + n)   lower bound of x_i   -> LowerBoundId(i)
//   [n_ineq + n, n_ineq+2n) upper bound of x_i  -> UpperBoundId(i)
// Equalities are always active and are not part of the active set.
//
// Tolerances are absolute and applied to row-norm-scaled quantities: a row a'x >= b is
// satisfied when (a'x - b) / |a| >= -feasibility_tolerance. Units follow the caller's.
#pragma once

#include <Eigen/Core>
#include <span>
#include <vector>

#include "qp/block_cholesky.h"

namespace stride::qp {

enum class QpStatus {
  kOptimal,         // KKT conditions hold within the tolerances
  kInfeasible,      // constraints are inconsistent (primal infeasible)
  kNonConvex,       // H is not (numerically) positive definite, or not factorised
  kIterationLimit,  // max_iterations active-set changes; x is the last dual-feasible
                    // iterate (it may violate constraints)
  kInvalidInput,    // size mismatch with Configure(), NaN/Inf where not allowed,
                    // lb > ub, an invalid warm-start index, an asymmetric or
                    // non-finite H, or Solve() before Configure()
};

const char* ToString(QpStatus status);

struct QpSettings {
  // Cap on active-set changes (adds + drops) per Solve. 0 -> max(50, 5 (n + m)) with
  // m = n_eq + n_ineq (+ n when bounds are passed), as recommended for GI.
  int max_iterations = 0;
  // Absolute tolerance on the row-norm-scaled constraint violation [caller units of x].
  double feasibility_tolerance = 1e-9;
  // H is rejected as non-convex when min_i L_ii^2 < pd_tolerance * max_i |H_ii|.
  double pd_tolerance = 1e-13;
  // A new constraint normal a is treated as linearly dependent on the active normals
  // when |component of L^{-1} a orthogonal to them| <= tolerance * |L^{-1} a|.
  double linear_dependence_tolerance = 1e-10;
  // Reject H when |H - H'|_max > symmetry_tolerance * max(1, |H|_max).
  double symmetry_tolerance = 1e-10;
  // When true and no explicit SetWarmStart() is pending, each Solve starts from the
  // active set of the previous Solve (receding-horizon / SQP use).
  bool warm_start_from_previous = false;
};

class DenseQpSolver {
 public:
  DenseQpSolver() = default;

  // Sizes all workspaces for n variables, n_eq equality rows and n_ineq inequality
  // rows (bounds need no extra configuration). n >= 1, n_eq, n_ineq >= 0.
  // Throws std::invalid_argument on bad sizes or settings. Drops any factorisation.
  void Configure(int n, int n_eq, int n_ineq, const QpSettings& settings = {});

  // Cholesky-factorises H (n x n, symmetric; only its lower triangle is read for the
  // factor, the whole matrix for the symmetry check) and precomputes L^{-T}.
  // Returns false (and the following Solve() returns kNonConvex, or kInvalidInput for
  // a wrong size / non-finite H / asymmetric H) when H is not usable. Real-time note:
  // O(n^3); Eigen may use heap scratch for large n, so keep it out of hard loops.
  bool FactorizeHessian(const Eigen::MatrixXd& H);

  // Same for a block-diagonal H = diag(H_0, ..., H_{k-1}), block_sizes s_b > 0 summing
  // to n (a DoF's spline states, single slack variables...). Entries of H outside the
  // blocks must be exactly 0 (else false / kInvalidInput). Cost O(sum_b s_b^3 + n^2).
  // Reuse, by exact comparison: a block equal to the same block of the previous
  // factorisation (same block sizes) is kept, a block equal to an earlier block of H
  // copies its factor; when every block is unchanged the solver also keeps its
  // equality and warm-start factorisations (hessian_unchanged() is then true).
  // Results equal those of the dense overload up to rounding.
  bool FactorizeHessian(const Eigen::MatrixXd& H, std::span<const int> block_sizes);

  // Solves with the Hessian of the last successful FactorizeHessian().
  // g: n. A_eq: n_eq x n, b_eq: n_eq (finite). A_in: n_ineq x n, b_in: n_ineq
  // (-inf allowed: row ignored; +inf gives kInfeasible). x: output only (the dual
  // method starts from -H^{-1} g, never from x), resized to n if needed (pass a vector
  // of size n to stay allocation-free). Zero-size matrices are fine for absent blocks.
  // Zero rows are void (0 >= b with b <= tol) or infeasible; dependent equality rows
  // are skipped when consistent and give kInfeasible otherwise.
  QpStatus Solve(const Eigen::Ref<const Eigen::VectorXd>& g, const Eigen::Ref<const Eigen::MatrixXd>& A_eq,
                 const Eigen::Ref<const Eigen::VectorXd>& b_eq, const Eigen::Ref<const Eigen::MatrixXd>& A_in,
                 const Eigen::Ref<const Eigen::VectorXd>& b_in, Eigen::VectorXd& x);

  // Same with simple bounds lb <= x <= ub (size n; -inf / +inf entries mean "none";
  // lb_i == ub_i fixes x_i; lb_i > ub_i is kInvalidInput). A bound needs no O(n^2)
  // product J'a per active-set change (J'e_i is a row of J), unlike a row of A_in.
  QpStatus Solve(const Eigen::Ref<const Eigen::VectorXd>& g, const Eigen::Ref<const Eigen::MatrixXd>& A_eq,
                 const Eigen::Ref<const Eigen::VectorXd>& b_eq, const Eigen::Ref<const Eigen::MatrixXd>& A_in,
                 const Eigen::Ref<const Eigen::VectorXd>& b_in, const Eigen::Ref<const Eigen::VectorXd>& lb,
                 const Eigen::Ref<const Eigen::VectorXd>& ub, Eigen::VectorXd& x);

  // Convenience: FactorizeHessian(H) then Solve(...). Returns kNonConvex /
  // kInvalidInput when the factorisation fails.
  QpStatus Solve(const Eigen::MatrixXd& H, const Eigen::Ref<const Eigen::VectorXd>& g,
                 const Eigen::Ref<const Eigen::MatrixXd>& A_eq, const Eigen::Ref<const Eigen::VectorXd>& b_eq,
                 const Eigen::Ref<const Eigen::MatrixXd>& A_in, const Eigen::Ref<const Eigen::VectorXd>& b_in,
                 Eigen::VectorXd& x);

  // Declares where A_in's nonzeros can be: row j's entries outside the columns
  // col_index[row_ptr[j] .. row_ptr[j+1]) (CSR, increasing within [0, n)) are zero. This
  // is the caller's promise and is not checked: Solve() then reads only these entries
  // of A_in (O(nnz) instead of scanning all n_ineq x n). The spans are kept, not copied:
  // their storage must stay unchanged until the next call or Configure(); empty spans
  // go back to scanning. O(nnz) validation, no allocation; throws
  // std::invalid_argument on a malformed pattern.
  void SetInequalitySparsity(std::span<const int> row_ptr, std::span<const int> col_index);

  // Warm start for the next Solve() only: inequality ids (see index space above)
  // believed active at the optimum. The solver adds them first, drops those whose
  // multipliers come out negative or whose normals are linearly dependent, then runs
  // the normal dual iterations, so a wrong guess costs time, never correctness.
  // Ids are validated in Solve() (kInvalidInput when out of range). No allocation
  // for up to n_ineq + 2n ids; more ids are truncated.
  // Factorisation reuse: the leading part of the previous solve's final active list
  // whose rows are requested again and unchanged (bitwise; right-hand sides may
  // change) is kept without any update, so re-solving with the same constraint
  // matrices costs O(n^2 + m n) plus the genuinely new active-set changes.
  void SetWarmStart(std::span<const int> active_inequalities);
  void ClearWarmStart();

  // ---- results of the last Solve() ----
  QpStatus status() const { return status_; }
  // Number of dual iterations (constraint additions and removals in the dual loop)
  // of the last Solve. The warm-start setup (adding the given rows, dropping those
  // with negative multipliers) is one factorisation pass and is not counted.
  int iterations() const { return iterations_; }
  // f(x) at the returned x, computed from H (not from the iteration's recursion).
  double objective() const { return objective_; }
  // Active inequality ids at the returned x (unordered).
  std::span<const int> active_set() const { return {active_out_.data(), static_cast<size_t>(n_active_out_)}; }
  const Eigen::VectorXd& equality_multipliers() const { return y_eq_; }    // n_eq
  const Eigen::VectorXd& inequality_multipliers() const { return y_in_; }  // n_ineq, >= 0
  const Eigen::VectorXd& bound_multipliers() const { return z_bound_; }    // n, signed

  int LowerBoundId(int i) const { return n_ineq_ + i; }
  int UpperBoundId(int i) const { return n_ineq_ + n_ + i; }

  int num_variables() const { return n_; }
  int num_equalities() const { return n_eq_; }
  int num_inequalities() const { return n_ineq_; }
  const QpSettings& settings() const { return settings_; }
  bool hessian_factorized() const { return factorized_; }
  // the last FactorizeHessian() found H unchanged (block overload only)
  bool hessian_unchanged() const { return hessian_unchanged_; }
  // Hessian blocks factorised by the last FactorizeHessian() (reused / copied ones not)
  int hessian_blocks_factorized() const { return hessian_.factorized_blocks(); }

 private:
  // Constraint ids inside the solver: [0, n_eq) equalities, n_eq + inequality id.
  struct Problem;
  enum class RowState : char { kInactive, kActive, kIgnored };

  QpStatus SolveImpl(const Problem& problem, Eigen::VectorXd& x);
  QpStatus Prepare(const Problem& problem);
  // Steps of SolveImpl, in this order; none allocates.
  // Warm-start candidates into warm_[0, count): an explicit SetWarmStart() wins over
  // the previous active set (warm_start_from_previous). Consumes the request; returns
  // the count.
  int SelectWarmStart();
  // J_, R_, active_ with the equalities (never dropped; dependent rows marked in
  // eq_dependent_, checked by DependentEqualitiesHold): the longest requested, unchanged
  // (bitwise) prefix of the previous solve's active list, else the cached equality
  // factorisation (same A_eq bitwise), else added row by row and cached. Marks the
  // n_warm candidates in requested_ first.
  void StartFactorization(const Problem& problem, int n_warm);
  // Adds the candidates not active yet, skipping invalid ids, void rows and dependent
  // normals; clears their requested_ marks.
  void AddWarmStartRows(const Problem& problem, int n_warm);
  // Dual feasibility (GI) of a warm start: drops the active inequality with the most
  // negative multiplier and re-solves on the active set until every u >= 0.
  void DropNegativeWarmRows(const Problem& problem, Eigen::VectorXd& x);
  // Every dependent (skipped) equality row holds at x within feasibility_tolerance
  // (row-norm scaled).
  bool DependentEqualitiesHold(const Problem& problem, const Eigen::VectorXd& x) const;
  // Inequality id of the most violated inactive constraint at x (row-norm scaled, below
  // -feasibility_tolerance; rows, then bounds), -1 when none. Refreshes slack_in_.
  int MostViolatedConstraint(const Problem& problem, const Eigen::VectorXd& x);
  // One dual iteration for the entering constraint id c: partial steps drop blocking
  // rows until the full step adds c (kOptimal: c is active, u_ holds its multiplier);
  // kInfeasible (c dependent with nothing to drop, or not addable) or kIterationLimit
  // otherwise. Moves x; counts every step in iterations_.
  QpStatus StepToConstraint(const Problem& problem, int c, int max_iterations, Eigen::VectorXd& x);
  // d_ = J' a_c for constraint id c (O(n) for bounds, O(n^2) for rows).
  void ComputeD(const Problem& problem, int c);
  // a_c' x - b_c and the right-hand side b_c.
  double ConstraintValue(const Problem& problem, int c, const Eigen::VectorXd& x) const;
  double ConstraintRhs(const Problem& problem, int c) const;
  // Appends constraint c using d_ = J' a_c (and z_ = J2 d2 when z_is_step); false (no
  // change) when a_c is linearly dependent on the active normals.
  bool AddToActiveSet(int c, bool z_is_step = false);
  void RemoveFromActiveSet(int position);
  // Minimiser of f on {a_c' x = b_c, c active}: with w = R^{-T}(b_A - N' x0),
  // x = x0 + J1 w and u = R^{-1} w.
  void SolveOnActiveSet(const Problem& problem, Eigen::VectorXd& x);
  void StoreResults(const Problem& problem, const Eigen::VectorXd& x, QpStatus status);
  QpStatus Finish(const Problem& problem, const Eigen::VectorXd& x, QpStatus status);

  int n_ = 0, n_eq_ = 0, n_ineq_ = 0;
  QpSettings settings_;

  // Hessian data (kept across Solve calls).
  bool FactorizeImpl(const Eigen::MatrixXd& H, std::span<const int> block_sizes, bool reuse);

  bool factorized_ = false;
  bool hessian_unchanged_ = false;
  QpStatus factorization_status_ = QpStatus::kNonConvex;
  BlockCholesky hessian_;  // H = L L' and J0 = L^{-T}
  Eigen::VectorXd x0_;     // unconstrained minimiser -H^{-1} g

  // Active-set factorisation: J = L^{-T} Q and Q' L^{-1} N = [R; 0], N = active normals.
  Eigen::MatrixXd J_;
  Eigen::MatrixXd R_;
  Eigen::VectorXd d_, z_, r_, u_, work_, row_, householder_, householder_w_;
  std::vector<int> active_;  // constraint ids, first n_active_ valid, equalities first
  int n_active_ = 0;
  int n_active_eq_ = 0;
  std::vector<RowState> state_;  // per inequality id
  std::vector<char> eq_dependent_;
  Eigen::VectorXd row_norm_eq_, row_norm_in_, slack_in_;
  // sparse copy of A_in (row j: sparse_count_[j] entries from offset j n), used when
  // fewer than a quarter of its entries are nonzero
  bool sparse_rows_ = false;
  std::vector<int> sparse_count_, sparse_col_;
  Eigen::VectorXd sparse_val_;
  // a caller's pattern (SetInequalitySparsity; the caller keeps the storage alive)
  bool pattern_set_ = false;
  std::span<const int> pattern_ptr_, pattern_col_;

  // Equality part of the factorisation, valid for (current H, A_eq_cache_).
  bool eq_cache_valid_ = false;
  Eigen::MatrixXd A_eq_cache_, J_eq_cache_, R_eq_cache_;
  std::vector<int> active_eq_cache_;
  std::vector<char> eq_dependent_cache_;
  int n_active_eq_cache_ = 0;

  // The previous solve's final factorisation (J_, R_, active_) and its row data.
  bool previous_valid_ = false;
  int n_previous_active_ = 0;
  int n_previous_active_eq_ = 0;
  Eigen::MatrixXd active_rows_;  // row i: A_in row of active position i
  std::vector<char> requested_;  // per inequality id: in the current warm set

  std::vector<int> warm_;
  int n_warm_ = 0;
  bool warm_pending_ = false;

  // Results.
  QpStatus status_ = QpStatus::kInvalidInput;
  int iterations_ = 0;
  double objective_ = 0.0;
  std::vector<int> active_out_;
  int n_active_out_ = 0;
  Eigen::VectorXd y_eq_, y_in_, z_bound_;
};

}  // namespace stride::qp
