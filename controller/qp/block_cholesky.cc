#include "qp/block_cholesky.h"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>

namespace stride::qp {
namespace {

// Blocks this small are cheaper to factorise than to compare with earlier ones.
constexpr int kMinCopiedBlock = 4;

}  // namespace

void BlockCholesky::Configure(int n) {
  n_ = n;
  valid_ = false;
  factorized_blocks_ = 0;
  block_start_.clear();
  block_start_.reserve(n + 1);
  H_.setZero(n, n);
  L_.setZero(n, n);
  J0_.setZero(n, n);
}

bool BlockCholesky::CheckStructure(const Eigen::MatrixXd& H, double symmetry_tolerance) const {
  const double limit = symmetry_tolerance * std::max(1.0, H.cwiseAbs().maxCoeff());
  for (int b = 0; b + 1 < static_cast<int>(block_start_.size()); ++b) {
    const int s = block_start_[b], e = block_start_[b + 1];
    for (int j = s; j < e; ++j) {
      // outside the diagonal block: exact zeros
      if (s > 0 && !(H.col(j).head(s).array() == 0.0).all()) return false;
      if (e < n_ && !(H.col(j).tail(n_ - e).array() == 0.0).all()) return false;
      for (int i = j + 1; i < e; ++i) {
        if (std::abs(H(i, j) - H(j, i)) > limit) return false;
      }
    }
  }
  return true;
}

bool BlockCholesky::FactorizeBlock(const Eigen::MatrixXd& H, int start, int size) {
  auto L = L_.block(start, start, size, size);
  L = H.block(start, start, size, size);
  Eigen::Ref<Eigen::MatrixXd> in_place(L);
  const Eigen::LLT<Eigen::Ref<Eigen::MatrixXd>, Eigen::Lower> llt(in_place);
  if (llt.info() != Eigen::Success) return false;
  // J0 = L^{-T}: column j solves L' x = e_j by back substitution (x_i = 0 for i > j);
  // n^3 / 6 multiply-adds, half of a triangular solve with a full identity
  auto J0 = J0_.block(start, start, size, size);
  for (int j = 0; j < size; ++j) {
    auto x = J0.col(j);
    x.tail(size - j - 1).setZero();
    x(j) = 1.0 / L(j, j);
    for (int i = j - 1; i >= 0; --i) {
      x(i) = -L.col(i).segment(i + 1, j - i).dot(x.segment(i + 1, j - i)) / L(i, i);
    }
  }
  return true;
}

BlockCholesky::Result BlockCholesky::Factorize(const Eigen::MatrixXd& H, std::span<const int> block_sizes,
                                               double symmetry_tolerance, double pd_tolerance, bool reuse) {
  factorized_blocks_ = 0;
  int total = 0;
  for (const int s : block_sizes) {
    if (s < 1) total = -1;
    if (total < 0) break;
    total += s;
  }
  // (finiteness: outside the blocks implied by the exact-zero check, inside checked
  // per changed block below; an unchanged block equals a checked one)
  if (n_ == 0 || H.rows() != n_ || H.cols() != n_ || total != n_) {
    valid_ = false;
    return Result::kInvalidInput;
  }
  bool same_structure = valid_ && block_sizes.size() + 1 == block_start_.size();
  for (size_t b = 0; same_structure && b < block_sizes.size(); ++b) {
    same_structure = block_start_[b + 1] - block_start_[b] == block_sizes[b];
  }
  const bool compare_previous = reuse && same_structure;
  if (!same_structure) {
    block_start_.assign(1, 0);
    for (const int s : block_sizes) block_start_.push_back(block_start_.back() + s);
    J0_.setZero();  // entries outside the blocks
  }
  if (!CheckStructure(H, symmetry_tolerance)) {
    valid_ = false;
    return Result::kInvalidInput;
  }
  bool unchanged = compare_previous;
  const int k = num_blocks();
  for (int b = 0; b < k; ++b) {
    const int s = block_start_[b], size = block_start_[b + 1] - s;
    const auto Hb = H.block(s, s, size, size);
    if (compare_previous && Hb == H_.block(s, s, size, size)) continue;
    unchanged = false;
    if (!Hb.allFinite()) {
      valid_ = false;
      return Result::kInvalidInput;
    }
    H_.block(s, s, size, size) = Hb;
    // an identical earlier block (e.g. x and y with equal weights) lends its factor
    int source = -1;
    for (int a = 0; size >= kMinCopiedBlock && a < b && source < 0; ++a) {
      const int sa = block_start_[a];
      if (block_start_[a + 1] - sa == size && H_.block(sa, sa, size, size) == Hb) source = a;
    }
    if (source >= 0) {
      const int sa = block_start_[source];
      L_.block(s, s, size, size) = L_.block(sa, sa, size, size);
      J0_.block(s, s, size, size) = J0_.block(sa, sa, size, size);
      continue;
    }
    if (!FactorizeBlock(H, s, size)) {
      valid_ = false;
      return Result::kNonConvex;
    }
    ++factorized_blocks_;
  }
  if (unchanged) return Result::kUnchanged;
  // LLT only fails on a non-positive pivot; a tiny positive pivot means H is
  // numerically singular and the dual method would take meaningless huge steps.
  const double min_pivot = L_.diagonal().minCoeff();
  const double max_diag = H_.diagonal().cwiseAbs().maxCoeff();
  if (!(min_pivot * min_pivot >= pd_tolerance * max_diag) || !(max_diag > 0.0)) {
    valid_ = false;
    return Result::kNonConvex;
  }
  valid_ = true;
  return Result::kFactorized;
}

void BlockCholesky::SolveInPlace(Eigen::Ref<Eigen::VectorXd> x) const {
  for (int b = 0; b + 1 < static_cast<int>(block_start_.size()); ++b) {
    const int s = block_start_[b], size = block_start_[b + 1] - s;
    const auto L = L_.block(s, s, size, size);
    auto xb = x.segment(s, size);
    L.triangularView<Eigen::Lower>().solveInPlace(xb);
    L.transpose().triangularView<Eigen::Upper>().solveInPlace(xb);
  }
}

void BlockCholesky::Multiply(const Eigen::Ref<const Eigen::VectorXd>& x, Eigen::Ref<Eigen::VectorXd> y) const {
  for (int b = 0; b + 1 < static_cast<int>(block_start_.size()); ++b) {
    const int s = block_start_[b], size = block_start_[b + 1] - s;
    y.segment(s, size).noalias() = H_.block(s, s, size, size).selfadjointView<Eigen::Lower>() * x.segment(s, size);
  }
}

}  // namespace stride::qp
