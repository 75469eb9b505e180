// The hierarchical QP on tiny problems with known answers and against independent
// references: pseudo-inverse null-space projection (equality hierarchies) and a single
// constrained QP (inequalities above an equality task).
#include "wbc/hierarchical_qp.h"

#include <gtest/gtest.h>

#include <Eigen/QR>
#include <limits>
#include <random>
#include <vector>

#include "test_support/malloc_counter.h"

namespace stride::wbc {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

TEST(HierarchicalQp, LowerEqualityTaskWorksInNullSpace) {
  // level 0: x0 = 1; level 1 (conflicting): x0 + x1 = 3, x0 = 5 -> x1 = 2, x0 stays 1
  HierarchicalQp ho;
  const std::vector<HoLevelLayout> layout = {{1, 0}, {2, 0}};
  ho.Configure(2, layout);
  ho.A(0) << 1, 0;
  ho.b(0) << 1;
  ho.A(1) << 1, 1, 1, 0;
  ho.b(1) << 3, 5;
  ASSERT_TRUE(ho.Solve());
  EXPECT_NEAR(ho.solution()[0], 1.0, 1e-7);
  EXPECT_NEAR(ho.solution()[1], 2.0, 1e-7);
  EXPECT_NEAR(ho.report(0).equality_residual, 0.0, 1e-7);
  EXPECT_NEAR(ho.report(1).equality_residual, 4.0, 1e-6);
  EXPECT_EQ(ho.report(0).null_space_dim, 1);
  EXPECT_EQ(ho.report(1).null_space_dim, 0);
}

TEST(HierarchicalQp, InequalityAboveEqualityTask) {
  // level 0: x0 + x1 <= 1; level 1: x = (2, 2) -> projection (0.5, 0.5)
  HierarchicalQp ho;
  const std::vector<HoLevelLayout> layout = {{0, 1}, {2, 0}};
  ho.Configure(2, layout);
  ho.D(0) << 1, 1;
  ho.f(0) << 1;
  ho.A(1).setIdentity();
  ho.b(1) << 2, 2;
  ASSERT_TRUE(ho.Solve());
  EXPECT_NEAR(ho.solution()[0], 0.5, 1e-7);
  EXPECT_NEAR(ho.solution()[1], 0.5, 1e-7);
  EXPECT_EQ(ho.report(0).status, HoLevelStatus::kSolved);
  EXPECT_LE(ho.report(0).max_violation, 1e-7);  // frozen margin 1e-8 |row|
}

TEST(HierarchicalQp, InfeasibleInequalitiesUseSlacksThatStayFrozen) {
  // level 0: x0 >= 2 and x0 <= 1 -> least violation x0 = 1.5 (slack 0.5 each);
  // level 1 asks x0 = 10 and x1 = 3: x0 must stay at 1.5, x1 is free
  HierarchicalQp ho;
  const std::vector<HoLevelLayout> layout = {{0, 2}, {2, 0}};
  ho.Configure(2, layout);
  ho.D(0) << -1, 0, 1, 0;
  ho.f(0) << -2, 1;
  ho.A(1).setIdentity();
  ho.b(1) << 10, 3;
  ASSERT_TRUE(ho.Solve());
  EXPECT_EQ(ho.report(0).status, HoLevelStatus::kSolvedWithSlack);
  EXPECT_NEAR(ho.slack(0)[0], 0.5, 1e-6);
  EXPECT_NEAR(ho.slack(0)[1], 0.5, 1e-6);
  EXPECT_NEAR(ho.solution()[0], 1.5, 1e-6);
  EXPECT_NEAR(ho.solution()[1], 3.0, 1e-6);
}

TEST(HierarchicalQp, IgnoredRowsAndFixedVariables) {
  HierarchicalQp ho;
  const std::vector<HoLevelLayout> layout = {{0, 2}, {3, 0}};
  ho.Configure(3, layout);
  ho.D(0) << 1, 0, 0, 0, 1, 0;
  ho.f(0) << kInf, 0.25;  // first row ignored
  ho.A(1).setIdentity();
  ho.b(1) << 4, 4, 4;
  const std::vector<char> free = {1, 1, 0};
  ho.SetFreeVariables(free);
  ASSERT_TRUE(ho.Solve());
  EXPECT_NEAR(ho.solution()[0], 4.0, 1e-7);
  EXPECT_NEAR(ho.solution()[1], 0.25, 1e-7);
  EXPECT_EQ(ho.solution()[2], 0.0);
}

// reference for equality-only hierarchies: x_p = x_{p-1} + (A_p N)^+ (b_p - A_p x_{p-1}),
// N <- N (I - (A_p N)^+ (A_p N))
Eigen::VectorXd PseudoInverseCascade(const std::vector<Eigen::MatrixXd>& A, const std::vector<Eigen::VectorXd>& b,
                                     int n) {
  Eigen::VectorXd x = Eigen::VectorXd::Zero(n);
  Eigen::MatrixXd N = Eigen::MatrixXd::Identity(n, n);
  for (size_t p = 0; p < A.size(); ++p) {
    const Eigen::MatrixXd AN = A[p] * N;
    Eigen::CompleteOrthogonalDecomposition<Eigen::MatrixXd> cod(AN.rows(), AN.cols());
    cod.setThreshold(1e-10);  // before compute(): the complete step uses the rank
    cod.compute(AN);
    const Eigen::MatrixXd pinv = cod.pseudoInverse();
    x += N * pinv * (b[p] - A[p] * x);
    N = N * (Eigen::MatrixXd::Identity(n, n) - pinv * AN);
  }
  return x;
}

TEST(HierarchicalQp, EqualityCascadeMatchesPseudoInverseReference) {
  std::mt19937 rng(7);
  std::normal_distribution<double> normal;
  for (int trial = 0; trial < 20; ++trial) {
    const int n = 10;
    const std::vector<HoLevelLayout> layout = {{3, 0}, {4, 0}, {5, 0}};
    HierarchicalQp ho;
    HoSettings settings;
    settings.regularization = 1e-12;
    ho.Configure(n, layout, settings);
    std::vector<Eigen::MatrixXd> A;
    std::vector<Eigen::VectorXd> b;
    for (int p = 0; p < 3; ++p) {
      Eigen::MatrixXd a = Eigen::MatrixXd::NullaryExpr(layout[p].equality_rows, n, [&] { return normal(rng); });
      if (p == 1) a.row(3) = a.row(0) + a.row(1);  // rank-deficient level
      const Eigen::VectorXd rhs = Eigen::VectorXd::NullaryExpr(a.rows(), [&] { return normal(rng); });
      ho.A(p) = a;
      ho.b(p) = rhs;
      A.push_back(a);
      b.push_back(rhs);
    }
    ASSERT_TRUE(ho.Solve());
    const Eigen::VectorXd reference = PseudoInverseCascade(A, b, n);
    EXPECT_LT((ho.solution() - reference).norm(), 1e-6 * (1 + reference.norm())) << trial;
    EXPECT_EQ(ho.report(0).null_space_dim, 7);
    EXPECT_EQ(ho.report(1).null_space_dim, 4);
    EXPECT_EQ(ho.report(2).null_space_dim, 0);
  }
}

TEST(HierarchicalQp, InequalityLevelMatchesSingleConstrainedQp) {
  // level 0: random D x <= f (feasible at 0), level 1: |A x - b|^2 with A full column rank
  // == min |A x - b|^2 s.t. D x <= f solved directly
  std::mt19937 rng(11);
  std::normal_distribution<double> normal;
  const int n = 6, k = 8, m = 9;
  for (int trial = 0; trial < 20; ++trial) {
    HierarchicalQp ho;
    HoSettings settings;
    settings.regularization = 1e-12;
    const std::vector<HoLevelLayout> layout = {{0, k}, {m, 0}};
    ho.Configure(n, layout, settings);
    const Eigen::MatrixXd D = Eigen::MatrixXd::NullaryExpr(k, n, [&] { return normal(rng); });
    const Eigen::VectorXd f = Eigen::VectorXd::NullaryExpr(k, [&] { return 0.1 + std::abs(normal(rng)); });
    const Eigen::MatrixXd A = Eigen::MatrixXd::NullaryExpr(m, n, [&] { return normal(rng); });
    const Eigen::VectorXd b = 5.0 * Eigen::VectorXd::NullaryExpr(m, [&] { return normal(rng); });
    ho.D(0) = D;
    ho.f(0) = f;
    ho.A(1) = A;
    ho.b(1) = b;
    ASSERT_TRUE(ho.Solve());

    qp::DenseQpSolver direct;
    direct.Configure(n, 0, k);
    Eigen::VectorXd x(n);
    const Eigen::MatrixXd H = A.transpose() * A;
    const Eigen::VectorXd g = -A.transpose() * b;
    ASSERT_EQ(direct.Solve(H, g, Eigen::MatrixXd(0, n), Eigen::VectorXd(0), -D, -f, x), qp::QpStatus::kOptimal);
    EXPECT_LT((ho.solution() - x).norm(), 1e-6 * (1 + x.norm())) << trial;
    EXPECT_LE(ho.report(0).max_violation, 1e-7);
  }
}

TEST(HierarchicalQp, SolveDoesNotAllocate) {
  if (!testing::kMallocCounterAvailable) GTEST_SKIP() << "malloc is owned by the sanitizer";
  HierarchicalQp ho;
  const std::vector<HoLevelLayout> layout = {{2, 0}, {0, 4}, {3, 0}};
  ho.Configure(5, layout);
  ho.A(0) << 1, 1, 0, 0, 0, 0, 0, 1, 0, 0;
  ho.b(0) << 1, 2;
  ho.D(1) << 1, 0, 0, 0, 0, -1, 0, 0, 0, 0, 0, 0, 0, 0, 1, 0, 0, 0, 0, -1;
  ho.f(1) << 0.2, 0.2, 0.5, -1.0;  // x4 <= 0.5 and x4 >= 1 conflict -> slack path
  ho.A(2).setRandom();
  ho.b(2).setRandom();
  ASSERT_TRUE(ho.Solve());
  ASSERT_EQ(ho.report(1).status, HoLevelStatus::kSolvedWithSlack);
  std::size_t allocations = 0;
  {
    testing::MallocCounter counter;
    for (int i = 0; i < 10; ++i) ho.Solve();
    allocations = counter.count();
  }
  EXPECT_EQ(allocations, 0u);
}

}  // namespace
}  // namespace stride::wbc
