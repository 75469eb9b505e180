// Proves the real-time contract of DenseQpSolver::Solve: no heap allocation.
// Two independent guards: Eigen's runtime malloc check (EIGEN_RUNTIME_NO_MALLOC, with
// NDEBUG undefined so that its assertion is live) and a counting global operator new
// for everything that is not Eigen (std::vector growth, exceptions, strings).
#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <new>
#include <random>
#include <vector>

#include "qp/dense_qp.h"
#include "random_qp.h"

#ifndef EIGEN_RUNTIME_NO_MALLOC
#error "this test needs EIGEN_RUNTIME_NO_MALLOC"
#endif
#ifdef NDEBUG
#error "this test needs NDEBUG undefined so Eigen's malloc assertion fires"
#endif

namespace {
std::atomic<bool> g_counting{false};
std::atomic<int> g_news{0};
}  // namespace

void* operator new(std::size_t size) {
  if (g_counting.load()) g_news.fetch_add(1);
  if (void* p = std::malloc(size == 0 ? 1 : size)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }

namespace stride::qp {
namespace {

using testing::QpData;
using testing::RandomFeasibleQp;

class NoMallocGuard {
 public:
  NoMallocGuard() {
    g_news = 0;
    g_counting = true;
    Eigen::internal::set_is_malloc_allowed(false);
  }
  ~NoMallocGuard() {
    Eigen::internal::set_is_malloc_allowed(true);
    g_counting = false;
  }
};

TEST(DenseQpNoMalloc, GuardIsLive) {
  // the test below could not fail if the guard did nothing
  EXPECT_DEATH(
      {
        NoMallocGuard guard;
        Eigen::VectorXd v(1000);
        v.setOnes();
      },
      "");
  {
    NoMallocGuard guard;
    std::vector<int>* v = new std::vector<int>(10);
    // escape both blocks, or the optimiser may elide the new/delete pairs (it did once
    // inlining in this file changed)
    asm volatile("" : : "r"(v), "r"(v->data()) : "memory");
    delete v;
    EXPECT_GE(g_news.load(), 2);
  }
}

TEST(DenseQpNoMalloc, SolveDoesNotAllocate) {
  std::mt19937 rng(31);
  struct Case {
    int n, n_eq, n_in;
    bool bounds;
  };
  for (const Case& c : {Case{30, 18, 40, false}, Case{30, 18, 40, true}, Case{120, 40, 200, true}}) {
    QpData qp = RandomFeasibleQp(rng, c.n, c.n_eq, c.n_in, {.bounds = c.bounds, .gradient_scale = 10});
    QpSettings settings;
    settings.warm_start_from_previous = true;
    DenseQpSolver solver;
    solver.Configure(c.n, c.n_eq, c.n_in, settings);
    ASSERT_TRUE(solver.FactorizeHessian(qp.H));
    Eigen::VectorXd x(c.n);
    Eigen::VectorXd g2 = qp.g;
    g2.array() += 0.01;
    const std::vector<int> warm = {0, 1, 2, 5};
    Eigen::VectorXd g_nan = qp.g;
    g_nan(0) = std::numeric_limits<double>::quiet_NaN();
    QpStatus cold, warm_prev, warm_given, invalid;
    int iterations = 0;
    {
      NoMallocGuard guard;
      auto solve = [&](const Eigen::VectorXd& g) {
        return c.bounds ? solver.Solve(g, qp.A_eq, qp.b_eq, qp.A_in, qp.b_in, qp.lb, qp.ub, x)
                        : solver.Solve(g, qp.A_eq, qp.b_eq, qp.A_in, qp.b_in, x);
      };
      cold = solve(qp.g);
      iterations = solver.iterations();
      warm_prev = solve(g2);
      solver.SetWarmStart(warm);
      warm_given = solve(qp.g);
      // the rejection path must not allocate either (no strings, no exceptions)
      invalid = solve(g_nan);
      EXPECT_EQ(g_news.load(), 0);
    }
    EXPECT_EQ(cold, QpStatus::kOptimal);
    EXPECT_GT(iterations, 0);
    EXPECT_EQ(warm_prev, QpStatus::kOptimal);
    EXPECT_EQ(warm_given, QpStatus::kOptimal);
    EXPECT_EQ(invalid, QpStatus::kInvalidInput);
  }
}

TEST(DenseQpNoMalloc, BlockInputsDoNotAllocate) {
  std::mt19937 rng(32);
  QpData qp = RandomFeasibleQp(rng, 20, 5, 30);
  // constraint rows stored inside one bigger matrix, as a caller's workspace might
  Eigen::MatrixXd stacked(40, 20);
  stacked.topRows(5) = qp.A_eq;
  stacked.middleRows(5, 30) = qp.A_in;
  DenseQpSolver solver;
  solver.Configure(20, 5, 30);
  ASSERT_TRUE(solver.FactorizeHessian(qp.H));
  Eigen::VectorXd x(20), x_ref(20);
  ASSERT_EQ(solver.Solve(qp.g, qp.A_eq, qp.b_eq, qp.A_in, qp.b_in, x_ref), QpStatus::kOptimal);
  QpStatus status;
  {
    NoMallocGuard guard;
    status = solver.Solve(qp.g, stacked.topRows(5), qp.b_eq, stacked.middleRows(5, 30), qp.b_in, x);
    EXPECT_EQ(g_news.load(), 0);
  }
  EXPECT_EQ(status, QpStatus::kOptimal);
  EXPECT_EQ(x, x_ref);
}

TEST(DenseQpNoMalloc, BlockHessianFactorisationAndSolveDoNotAllocate) {
  // the motion optimizer's path: a block-diagonal H (blocks below Eigen's blocking size),
  // refactorised block by block between warm-started solves
  std::mt19937 rng(33);
  const std::vector<int> sizes = {21, 21, 21, 1, 1, 1};
  QpData qp = RandomFeasibleQp(rng, 66, 6, 90, {.bounds = true, .gradient_scale = 10});
  qp.H.setZero();
  int start = 0;
  for (const int s : sizes) {
    const Eigen::MatrixXd M = Eigen::MatrixXd::Random(s, s);
    qp.H.block(start, start, s, s) = M * M.transpose() + Eigen::MatrixXd::Identity(s, s);
    start += s;
  }
  Eigen::MatrixXd H2 = qp.H;
  H2.block(42, 42, 21, 21) *= 2.0;
  QpSettings settings;
  settings.warm_start_from_previous = true;
  DenseQpSolver solver;
  solver.Configure(66, 6, 90, settings);
  Eigen::VectorXd x(66);
  bool factorized[3];
  QpStatus status[3];
  {
    NoMallocGuard guard;
    factorized[0] = solver.FactorizeHessian(qp.H, sizes);
    status[0] = solver.Solve(qp.g, qp.A_eq, qp.b_eq, qp.A_in, qp.b_in, qp.lb, qp.ub, x);
    factorized[1] = solver.FactorizeHessian(qp.H, sizes);  // unchanged
    status[1] = solver.Solve(qp.g, qp.A_eq, qp.b_eq, qp.A_in, qp.b_in, qp.lb, qp.ub, x);
    factorized[2] = solver.FactorizeHessian(H2, sizes);  // one block changed
    status[2] = solver.Solve(qp.g, qp.A_eq, qp.b_eq, qp.A_in, qp.b_in, qp.lb, qp.ub, x);
    EXPECT_EQ(g_news.load(), 0);
  }
  for (int k = 0; k < 3; ++k) {
    EXPECT_TRUE(factorized[k]) << k;
    EXPECT_EQ(status[k], QpStatus::kOptimal) << k;
  }
}

}  // namespace
}  // namespace stride::qp
