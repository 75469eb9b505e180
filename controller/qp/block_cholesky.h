// Cholesky factorisation of a symmetric positive definite, block-diagonal matrix
//
//   H = diag(H_0, ..., H_{k-1}),  H_b of size s_b x s_b,  sum_b s_b = n,
//   H_b = L_b L_b',  L = diag(L_b),  and the dual active-set basis J0 = L^{-T}
//
// as the Goldfarb-Idnani solver (dense_qp.h) needs them. A dense matrix is the one-block
// case. Work is O(sum_b s_b^3) instead of O(n^3), and H x, H^{-1} x cost O(sum_b s_b^2).
//
// Reuse (Factorize with reuse = true): a block bitwise equal to the block at the same
// position of the previously factorised matrix (same block sizes) keeps its factor, and
// a block bitwise equal to an earlier block of the same size in the same matrix copies
// that block's factor. Exact comparisons only: reuse never changes a result.
//
// Lifecycle: Configure(n) allocates; Factorize() does not allocate for blocks below
// Eigen's blocking size (~32; larger blocks may use Eigen heap scratch); SolveInPlace()
// and Multiply() never allocate.
#pragma once

#include <Eigen/Core>
#include <span>
#include <vector>

namespace stride::qp {

class BlockCholesky {
 public:
  enum class Result {
    kFactorized,    // at least one block was (re)factorised
    kUnchanged,     // reuse: every block equals the previous factorisation's
    kInvalidInput,  // wrong size, non-finite, asymmetric, bad block sizes or a nonzero
                    // entry outside the diagonal blocks
    kNonConvex,     // a non-positive pivot, or min_i L_ii^2 < pd_tolerance max_i |H_ii|
  };

  // Sizes the workspaces for n x n matrices (n >= 1); drops any factorisation.
  void Configure(int n);

  // Factorises H (n x n). block_sizes: positive, summing to n; entries of H outside the
  // diagonal blocks must be exactly 0, within a block |H_ij - H_ji| <=
  // symmetry_tolerance max(1, |H|_max); only the lower triangle of a block is factorised.
  Result Factorize(const Eigen::MatrixXd& H, std::span<const int> block_sizes, double symmetry_tolerance,
                   double pd_tolerance, bool reuse);

  bool valid() const { return valid_; }
  // blocks factorised by the last Factorize() (not reused or copied)
  int factorized_blocks() const { return factorized_blocks_; }
  int num_blocks() const { return static_cast<int>(block_start_.size()) - 1; }

  // x <- H^{-1} x (x: n)
  void SolveInPlace(Eigen::Ref<Eigen::VectorXd> x) const;
  // y = H x (lower triangles of the blocks), y: n, not aliasing x
  void Multiply(const Eigen::Ref<const Eigen::VectorXd>& x, Eigen::Ref<Eigen::VectorXd> y) const;
  // J0 = L^{-T} (n x n, upper triangular blocks, zero outside them)
  const Eigen::MatrixXd& inverse_transpose_factor() const { return J0_; }

 private:
  bool CheckStructure(const Eigen::MatrixXd& H, double symmetry_tolerance) const;
  bool FactorizeBlock(const Eigen::MatrixXd& H, int start, int size);

  int n_ = 0;
  bool valid_ = false;
  int factorized_blocks_ = 0;
  std::vector<int> block_start_;  // num_blocks + 1 entries, last = n
  Eigen::MatrixXd H_;             // the factorised matrix (for reuse checks and H x)
  Eigen::MatrixXd L_;             // lower triangles of the blocks hold L_b
  Eigen::MatrixXd J0_;
};

}  // namespace stride::qp
