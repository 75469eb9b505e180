// The block-diagonal Hessian path of DenseQpSolver (FactorizeHessian(H, block_sizes)):
// same answers as the dense path and as Ipopt on random block-diagonal QPs, block reuse
// by exact comparison, and rejection of inputs that are not block-diagonal.
#include <gtest/gtest.h>

#include <limits>
#include <random>
#include <vector>

#include "ipopt_qp.h"
#include "qp/dense_qp.h"
#include "random_qp.h"

namespace stride::qp {
namespace {

using testing::MaxViolation;
using testing::QpData;
using testing::RandomFeasibleQp;
using testing::SolveWithIpopt;

// Random SPD block with condition number up to ~1e3.
Eigen::MatrixXd RandomSpdBlock(std::mt19937& rng, int size) {
  std::normal_distribution<double> normal;
  Eigen::MatrixXd M(size, size);
  for (int i = 0; i < M.size(); ++i) M.data()[i] = normal(rng);
  return M * M.transpose() / size + 1e-2 * (1.0 + std::abs(normal(rng))) * Eigen::MatrixXd::Identity(size, size);
}

// Random block sizes summing to n, with 1 x 1 blocks and a repeated block.
std::vector<int> RandomBlocks(std::mt19937& rng, int n) {
  std::vector<int> sizes;
  std::uniform_int_distribution<int> size_dist(1, 12);
  for (int left = n; left > 0;) {
    const int s = std::min(left, size_dist(rng));
    sizes.push_back(s);
    left -= s;
  }
  return sizes;
}

Eigen::MatrixXd BlockDiagonal(std::mt19937& rng, const std::vector<int>& sizes, bool repeat) {
  int n = 0;
  for (const int s : sizes) n += s;
  Eigen::MatrixXd H = Eigen::MatrixXd::Zero(n, n);
  int start = 0, previous_start = -1, previous_size = 0;
  for (const int s : sizes) {
    if (repeat && s == previous_size) {
      H.block(start, start, s, s) = H.block(previous_start, previous_start, s, s);
    } else {
      H.block(start, start, s, s) = RandomSpdBlock(rng, s);
    }
    previous_start = start;
    previous_size = s;
    start += s;
  }
  return H;
}

QpStatus SolveWith(DenseQpSolver& solver, const QpData& qp, Eigen::VectorXd& x) {
  if (qp.lb.size() == qp.n()) {
    return solver.Solve(qp.g, qp.A_eq, qp.b_eq, qp.A_in, qp.b_in, qp.lb, qp.ub, x);
  }
  return solver.Solve(qp.g, qp.A_eq, qp.b_eq, qp.A_in, qp.b_in, x);
}

TEST(BlockHessian, RandomBlockDiagonalQpsMatchDensePathAndIpopt) {
  std::mt19937 size_rng(777);
  int with_active = 0;
  for (int seed = 0; seed < 60; ++seed) {
    const int n = std::uniform_int_distribution<int>(2, 60)(size_rng);
    const int n_eq = std::uniform_int_distribution<int>(0, n - 1)(size_rng) / 3;
    const int n_in = std::uniform_int_distribution<int>(0, 3 * n)(size_rng);
    std::mt19937 rng(9000 + seed);
    QpData qp = RandomFeasibleQp(rng, n, n_eq, n_in, {.bounds = seed % 2 == 0, .gradient_scale = 5.0 + seed % 7});
    const std::vector<int> sizes = RandomBlocks(rng, n);
    qp.H = BlockDiagonal(rng, sizes, seed % 3 == 0);  // rows are feasible whatever H is
    DenseQpSolver dense, block;
    dense.Configure(n, n_eq, n_in);
    block.Configure(n, n_eq, n_in);
    ASSERT_TRUE(dense.FactorizeHessian(qp.H));
    ASSERT_TRUE(block.FactorizeHessian(qp.H, sizes)) << seed;
    Eigen::VectorXd x_dense(n), x_block(n);
    ASSERT_EQ(SolveWith(dense, qp, x_dense), QpStatus::kOptimal) << seed;
    ASSERT_EQ(SolveWith(block, qp, x_block), QpStatus::kOptimal) << seed;
    const double scale = 1.0 + x_dense.cwiseAbs().maxCoeff();
    EXPECT_LT((x_block - x_dense).cwiseAbs().maxCoeff(), 1e-9 * scale) << seed;
    EXPECT_NEAR(block.objective(), dense.objective(), 1e-9 * (1.0 + std::abs(dense.objective())));
    EXPECT_LT(MaxViolation(qp, x_block), 1e-8) << seed;
    const testing::IpoptResult ref = SolveWithIpopt(qp);
    ASSERT_TRUE(ref.success) << seed;
    EXPECT_LT((x_block - ref.x).cwiseAbs().maxCoeff(), 1e-5 * (1.0 + ref.x.cwiseAbs().maxCoeff())) << seed;
    if (!block.active_set().empty()) ++with_active;
  }
  EXPECT_GT(with_active, 40);
}

TEST(BlockHessian, UnchangedBlocksAreKeptAndEqualBlocksFactorisedOnce) {
  std::mt19937 rng(5);
  const std::vector<int> sizes = {10, 10, 1, 1, 8};
  QpData qp = RandomFeasibleQp(rng, 30, 4, 40, {.bounds = true, .gradient_scale = 10});
  qp.H = BlockDiagonal(rng, sizes, /*repeat=*/true);  // block 1 = block 0, slacks alike
  DenseQpSolver solver;
  solver.Configure(30, 4, 40);
  ASSERT_TRUE(solver.FactorizeHessian(qp.H, sizes));
  EXPECT_FALSE(solver.hessian_unchanged());
  EXPECT_EQ(solver.hessian_blocks_factorized(), 4);  // the repeated 10 x 10 block is copied
  Eigen::VectorXd x1(30), x2(30), x_fresh(30);
  ASSERT_EQ(SolveWith(solver, qp, x1), QpStatus::kOptimal);

  // the same H again: nothing is factorised, the answer is bitwise the same
  ASSERT_TRUE(solver.FactorizeHessian(qp.H, sizes));
  EXPECT_TRUE(solver.hessian_unchanged());
  EXPECT_EQ(solver.hessian_blocks_factorized(), 0);
  ASSERT_EQ(SolveWith(solver, qp, x2), QpStatus::kOptimal);
  EXPECT_EQ(x1, x2);

  // one block changes: only it is factorised, and the result is a fresh solver's
  qp.H.block(22, 22, 8, 8) += 0.5 * Eigen::MatrixXd::Identity(8, 8);
  ASSERT_TRUE(solver.FactorizeHessian(qp.H, sizes));
  EXPECT_FALSE(solver.hessian_unchanged());
  EXPECT_EQ(solver.hessian_blocks_factorized(), 1);
  ASSERT_EQ(SolveWith(solver, qp, x2), QpStatus::kOptimal);
  DenseQpSolver fresh;
  fresh.Configure(30, 4, 40);
  ASSERT_TRUE(fresh.FactorizeHessian(qp.H, sizes));
  ASSERT_EQ(SolveWith(fresh, qp, x_fresh), QpStatus::kOptimal);
  EXPECT_EQ(x2, x_fresh);

  // the dense overload afterwards (one block) refactorises everything
  ASSERT_TRUE(solver.FactorizeHessian(qp.H));
  ASSERT_EQ(SolveWith(solver, qp, x2), QpStatus::kOptimal);
  EXPECT_LT((x2 - x_fresh).cwiseAbs().maxCoeff(), 1e-9 * (1.0 + x_fresh.cwiseAbs().maxCoeff()));
}

TEST(BlockHessian, WarmStartedSequenceMatchesFreshSolves) {
  // receding-horizon use: warm start from the previous solve, the Hessian unchanged in
  // most steps and one block changing in others
  std::mt19937 rng(11);
  const std::vector<int> sizes = {12, 12, 12, 1, 1};
  QpData qp = RandomFeasibleQp(rng, 38, 0, 70, {.bounds = true, .gradient_scale = 15});
  qp.H = BlockDiagonal(rng, sizes, true);
  QpSettings settings;
  settings.warm_start_from_previous = true;
  DenseQpSolver warm;
  warm.Configure(38, 0, 70, settings);
  std::normal_distribution<double> normal;
  for (int step = 0; step < 12; ++step) {
    if (step % 4 == 3) qp.H.block(24, 24, 12, 12) *= 1.1;
    for (int i = 0; i < qp.n(); ++i) qp.g(i) += 0.3 * normal(rng);
    ASSERT_TRUE(warm.FactorizeHessian(qp.H, sizes));
    EXPECT_EQ(warm.hessian_unchanged(), step > 0 && step % 4 != 3) << step;
    Eigen::VectorXd x_warm(38), x_fresh(38);
    ASSERT_EQ(SolveWith(warm, qp, x_warm), QpStatus::kOptimal) << step;
    DenseQpSolver fresh;
    fresh.Configure(38, 0, 70);
    ASSERT_TRUE(fresh.FactorizeHessian(qp.H));
    ASSERT_EQ(SolveWith(fresh, qp, x_fresh), QpStatus::kOptimal) << step;
    EXPECT_LT((x_warm - x_fresh).norm(), 1e-9 * (1.0 + x_fresh.norm())) << step;
  }
}

TEST(BlockHessian, RejectsWhatIsNotBlockDiagonalOrNotConvex) {
  std::mt19937 rng(3);
  const std::vector<int> sizes = {3, 2};
  Eigen::MatrixXd H = BlockDiagonal(rng, sizes, false);
  DenseQpSolver solver;
  solver.Configure(5, 0, 0);
  const Eigen::MatrixXd A(0, 5);
  const Eigen::VectorXd b(0), g = Eigen::VectorXd::Ones(5);
  Eigen::VectorXd x(5);
  Eigen::MatrixXd coupled = H;
  coupled(4, 0) = coupled(0, 4) = 1e-12;  // outside the blocks
  EXPECT_FALSE(solver.FactorizeHessian(coupled, sizes));
  EXPECT_EQ(solver.Solve(g, A, b, A, b, x), QpStatus::kInvalidInput);
  const std::vector<int> short_sizes = {3, 1}, zero_size = {3, 0, 2};
  EXPECT_FALSE(solver.FactorizeHessian(H, short_sizes));
  EXPECT_FALSE(solver.FactorizeHessian(H, zero_size));
  Eigen::MatrixXd asymmetric = H;
  asymmetric(1, 0) += 1e-3;
  EXPECT_FALSE(solver.FactorizeHessian(asymmetric, sizes));
  EXPECT_EQ(solver.Solve(g, A, b, A, b, x), QpStatus::kInvalidInput);
  Eigen::MatrixXd indefinite = H;
  indefinite.block(3, 3, 2, 2) = -Eigen::MatrixXd::Identity(2, 2);
  EXPECT_FALSE(solver.FactorizeHessian(indefinite, sizes));
  EXPECT_EQ(solver.Solve(g, A, b, A, b, x), QpStatus::kNonConvex);
  // a valid H afterwards works, and the unconstrained minimiser is -H^{-1} g
  ASSERT_TRUE(solver.FactorizeHessian(H, sizes));
  ASSERT_EQ(solver.Solve(g, A, b, A, b, x), QpStatus::kOptimal);
  EXPECT_LT((H * x + g).cwiseAbs().maxCoeff(), 1e-10);
  // after a failure nothing is reused: a changed-then-restored H is refactorised
  EXPECT_FALSE(solver.FactorizeHessian(indefinite, sizes));
  ASSERT_TRUE(solver.FactorizeHessian(H, sizes));
  EXPECT_FALSE(solver.hessian_unchanged());
  EXPECT_EQ(solver.hessian_blocks_factorized(), 2);
  // non-finite entries, inside a block (also right after a factorisation that would let
  // unchanged blocks be kept) and outside the blocks
  for (const double bad : {std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::infinity()}) {
    ASSERT_TRUE(solver.FactorizeHessian(H, sizes));
    Eigen::MatrixXd inside = H;
    inside(4, 4) = bad;
    EXPECT_FALSE(solver.FactorizeHessian(inside, sizes));
    EXPECT_EQ(solver.Solve(g, A, b, A, b, x), QpStatus::kInvalidInput);
    Eigen::MatrixXd outside = H;
    outside(0, 4) = outside(4, 0) = bad;
    EXPECT_FALSE(solver.FactorizeHessian(outside, sizes));
    EXPECT_EQ(solver.Solve(g, A, b, A, b, x), QpStatus::kInvalidInput);
  }
}

}  // namespace
}  // namespace stride::qp
