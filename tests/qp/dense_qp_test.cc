// Tests of the Goldfarb-Idnani solver: closed-form tiny problems, a seeded random
// cross-check against Ipopt, degenerate / infeasible / non-convex / invalid inputs,
// warm start and Hessian factorisation reuse.
#include "qp/dense_qp.h"

#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <Eigen/QR>
#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <stdexcept>
#include <vector>

#include "ipopt_qp.h"
#include "random_qp.h"

namespace stride::qp {
namespace {

using testing::IpoptResult;
using testing::MaxViolation;
using testing::Objective;
using testing::QpData;
using testing::RandomFeasibleQp;
using testing::RandomQpOptions;
using testing::SolveWithIpopt;

constexpr double kInf = std::numeric_limits<double>::infinity();

QpStatus SolveOurs(const QpData& qp, DenseQpSolver& solver, Eigen::VectorXd& x, const QpSettings& settings = {}) {
  solver.Configure(qp.n(), static_cast<int>(qp.b_eq.size()), static_cast<int>(qp.b_in.size()), settings);
  if (!solver.FactorizeHessian(qp.H)) return solver.Solve(qp.g, qp.A_eq, qp.b_eq, qp.A_in, qp.b_in, x);
  if (qp.lb.size() == qp.n()) {
    return solver.Solve(qp.g, qp.A_eq, qp.b_eq, qp.A_in, qp.b_in, qp.lb, qp.ub, x);
  }
  return solver.Solve(qp.g, qp.A_eq, qp.b_eq, qp.A_in, qp.b_in, x);
}

QpData Empty(int n) {
  QpData qp;
  qp.H = Eigen::MatrixXd::Identity(n, n);
  qp.g = Eigen::VectorXd::Zero(n);
  qp.A_eq.resize(0, n);
  qp.b_eq.resize(0);
  qp.A_in.resize(0, n);
  qp.b_in.resize(0);
  return qp;
}

// KKT residual of our own multipliers: |Hx + g - A_eq'y - A_in'y_in - z|_inf, plus the
// sign and complementarity conditions, relative to the data scale.
void ExpectKkt(const QpData& qp, const DenseQpSolver& solver, const Eigen::VectorXd& x, double tol = 1e-7) {
  Eigen::VectorXd stat = qp.H * x + qp.g;
  if (qp.b_eq.size() > 0) stat -= qp.A_eq.transpose() * solver.equality_multipliers();
  if (qp.b_in.size() > 0) stat -= qp.A_in.transpose() * solver.inequality_multipliers();
  stat -= solver.bound_multipliers();
  const double scale = 1.0 + (qp.H * x).cwiseAbs().maxCoeff() + qp.g.cwiseAbs().maxCoeff();
  EXPECT_LT(stat.cwiseAbs().maxCoeff(), tol * scale);
  for (int j = 0; j < qp.b_in.size(); ++j) {
    const double y = solver.inequality_multipliers()(j);
    EXPECT_GE(y, 0.0);
    EXPECT_LT(std::abs(y * (qp.A_in.row(j).dot(x) - qp.b_in(j))), tol * scale * (1 + std::abs(y)));
  }
  for (int i = 0; i < solver.bound_multipliers().size(); ++i) {
    const double z = solver.bound_multipliers()(i);
    if (z > 0.0) {
      EXPECT_NEAR(x(i), qp.lb(i), 1e-8);
    } else if (z < 0.0) {
      EXPECT_NEAR(x(i), qp.ub(i), 1e-8);
    }
  }
}

// ---------------------------------------------------------------- closed form

TEST(DenseQpClosedForm, UnconstrainedIsNewtonStep) {
  QpData qp = Empty(3);
  qp.H << 4, 1, 0, 1, 3, 1, 0, 1, 2;
  qp.g << 1, -2, 3;
  DenseQpSolver solver;
  Eigen::VectorXd x;
  ASSERT_EQ(SolveOurs(qp, solver, x), QpStatus::kOptimal);
  const Eigen::VectorXd expected = -qp.H.ldlt().solve(qp.g);
  EXPECT_LT((x - expected).norm(), 1e-12);
  EXPECT_NEAR(solver.objective(), -0.5 * qp.g.dot(qp.H.ldlt().solve(qp.g)), 1e-12);
  EXPECT_EQ(solver.iterations(), 0);
  EXPECT_TRUE(solver.active_set().empty());
}

TEST(DenseQpClosedForm, ProjectionOntoHalfspace) {
  // min 1/2|x - p|^2 s.t. a'x >= b with a'p < b  ->  x = p + (b - a'p) a / |a|^2
  QpData qp = Empty(3);
  const Eigen::Vector3d p(1.0, -2.0, 0.5), a(1.0, 2.0, -2.0);
  const double b = 4.0;
  qp.g = -p;
  qp.A_in = a.transpose();
  qp.b_in = Eigen::VectorXd::Constant(1, b);
  DenseQpSolver solver;
  Eigen::VectorXd x;
  ASSERT_EQ(SolveOurs(qp, solver, x), QpStatus::kOptimal);
  const Eigen::Vector3d expected = p + (b - a.dot(p)) / a.squaredNorm() * a;
  EXPECT_LT((x - expected).norm(), 1e-12);
  EXPECT_NEAR(solver.inequality_multipliers()(0), (b - a.dot(p)) / a.squaredNorm(), 1e-12);
  ASSERT_EQ(solver.active_set().size(), 1u);
  EXPECT_EQ(solver.active_set()[0], 0);
}

TEST(DenseQpClosedForm, EqualityConstrainedMatchesKktSolve) {
  QpData qp = Empty(4);
  qp.H << 5, 1, 0, 0, 1, 4, 1, 0, 0, 1, 3, 1, 0, 0, 1, 2;
  qp.g << 1, 2, -1, 0.5;
  qp.A_eq.resize(2, 4);
  qp.A_eq << 1, 1, 1, 1, 1, -1, 2, 0;
  qp.b_eq.resize(2);
  qp.b_eq << 1, -0.5;
  Eigen::MatrixXd K = Eigen::MatrixXd::Zero(6, 6);
  K.topLeftCorner(4, 4) = qp.H;
  K.topRightCorner(4, 2) = -qp.A_eq.transpose();
  K.bottomLeftCorner(2, 4) = qp.A_eq;
  Eigen::VectorXd rhs(6);
  rhs << -qp.g, qp.b_eq;
  const Eigen::VectorXd sol = K.fullPivLu().solve(rhs);
  DenseQpSolver solver;
  Eigen::VectorXd x;
  ASSERT_EQ(SolveOurs(qp, solver, x), QpStatus::kOptimal);
  EXPECT_LT((x - sol.head(4)).norm(), 1e-12);
  EXPECT_LT((solver.equality_multipliers() - sol.tail(2)).norm(), 1e-12);
}

TEST(DenseQpClosedForm, BoxConstrainedSeparableIsClipping) {
  // diagonal H: the optimum is the clipped unconstrained minimiser, per coordinate
  QpData qp = Empty(5);
  qp.H.diagonal() << 1, 2, 3, 4, 5;
  qp.g << -3, 4, 0.5, -10, 1;
  qp.lb = Eigen::VectorXd::Constant(5, -1.0);
  qp.ub = Eigen::VectorXd::Constant(5, 1.0);
  qp.lb(2) = -kInf;
  qp.ub(4) = kInf;
  DenseQpSolver solver;
  Eigen::VectorXd x;
  ASSERT_EQ(SolveOurs(qp, solver, x), QpStatus::kOptimal);
  for (int i = 0; i < 5; ++i) {
    const double free_min = -qp.g(i) / qp.H(i, i);
    EXPECT_NEAR(x(i), std::clamp(free_min, qp.lb(i), qp.ub(i)), 1e-13) << i;
  }
  // active: ub of x0 (3 > 1), lb of x1 (-2 < -1), ub of x3 (2.5 > 1)
  std::vector<int> active(solver.active_set().begin(), solver.active_set().end());
  std::sort(active.begin(), active.end());
  EXPECT_EQ(active, (std::vector<int>{solver.LowerBoundId(1), solver.UpperBoundId(0), solver.UpperBoundId(3)}));
  // stationarity on the active upper bound: z_0 = H_00 * ub_0 + g_0 = -2 (< 0)
  EXPECT_NEAR(solver.bound_multipliers()(0), qp.H(0, 0) * 1.0 + qp.g(0), 1e-12);
  ExpectKkt(qp, solver, x);
}

TEST(DenseQpClosedForm, TextbookTwoVariableProblem) {
  // min (x1-1)^2 + (x2-2.5)^2  s.t. x1 - 2x2 >= -2, -x1 - 2x2 >= -6, -x1 + 2x2 >= -2,
  // x >= 0 (Nocedal & Wright, example 16.4): optimum (1.4, 1.7).
  QpData qp = Empty(2);
  qp.H = 2.0 * Eigen::MatrixXd::Identity(2, 2);
  qp.g << -2.0, -5.0;
  qp.A_in.resize(5, 2);
  qp.A_in << 1, -2, -1, -2, -1, 2, 1, 0, 0, 1;
  qp.b_in.resize(5);
  qp.b_in << -2, -6, -2, 0, 0;
  DenseQpSolver solver;
  Eigen::VectorXd x;
  ASSERT_EQ(SolveOurs(qp, solver, x), QpStatus::kOptimal);
  EXPECT_NEAR(x(0), 1.4, 1e-12);
  EXPECT_NEAR(x(1), 1.7, 1e-12);
  EXPECT_NEAR(solver.inequality_multipliers()(0), 0.8, 1e-12);
  ExpectKkt(qp, solver, x);
}

// ---------------------------------------------------------------- vs Ipopt

struct SizeCase {
  int n, n_eq, n_in;
  bool bounds;
};

// Returns the number of active inequalities (rows and bounds) at our optimum, so the
// callers can check that the families really exercise the active-set logic.
int CompareWithIpopt(const QpData& qp, const char* label, int seed) {
  DenseQpSolver solver;
  Eigen::VectorXd x;
  const QpStatus status = SolveOurs(qp, solver, x);
  EXPECT_EQ(status, QpStatus::kOptimal) << label << " seed " << seed << ": " << ToString(status);
  const IpoptResult ref = SolveWithIpopt(qp);
  EXPECT_TRUE(ref.success) << label << " seed " << seed << " ipopt status " << ref.status;
  if (status != QpStatus::kOptimal || !ref.success) return 0;
  const double f = Objective(qp, x);
  EXPECT_NEAR(solver.objective(), f, 1e-9 * (1.0 + std::abs(f)));
  EXPECT_LT(std::abs(f - ref.objective) / std::max(1.0, std::abs(ref.objective)), 1e-6)
      << label << " seed " << seed << " ours " << f << " ipopt " << ref.objective;
  EXPECT_LT(MaxViolation(qp, x), 1e-8) << label << " seed " << seed;
  // strictly convex: the minimiser is unique, so the points must agree too
  EXPECT_LT((x - ref.x).cwiseAbs().maxCoeff(), 1e-5 * (1.0 + ref.x.cwiseAbs().maxCoeff())) << label << " seed " << seed;
  ExpectKkt(qp, solver, x);
  return static_cast<int>(solver.active_set().size());
}

TEST(DenseQpVsIpopt, RandomSmallAndMedium) {
  std::mt19937 size_rng(20240601);
  int count = 0, with_active = 0;
  for (int seed = 0; seed < 170; ++seed) {
    std::uniform_int_distribution<int> n_dist(1, 40);
    const int n = n_dist(size_rng);
    const int n_eq = std::uniform_int_distribution<int>(0, n - 1)(size_rng) / 2;
    const int n_in = std::uniform_int_distribution<int>(0, 3 * n)(size_rng);
    std::mt19937 rng(1000 + seed);
    RandomQpOptions options;
    options.bounds = seed % 3 == 0;
    options.gradient_scale = seed % 2 == 0 ? 3.0 : 20.0;
    if (CompareWithIpopt(RandomFeasibleQp(rng, n, n_eq, n_in, options), "small", seed) > 0) {
      ++with_active;
    }
    ++count;
  }
  EXPECT_EQ(count, 170);
  EXPECT_GT(with_active, 120);
}

TEST(DenseQpVsIpopt, RandomWbcSized) {
  // the whole-body-control size: 30 variables, 18 equalities, 40 inequalities
  for (int seed = 0; seed < 30; ++seed) {
    std::mt19937 rng(5000 + seed);
    RandomQpOptions options;
    options.bounds = seed % 2 == 1;
    options.gradient_scale = 5.0 + seed;
    EXPECT_GT(CompareWithIpopt(RandomFeasibleQp(rng, 30, 18, 40, options), "wbc", seed), 0);
  }
}

TEST(DenseQpVsIpopt, BadlyScaledRowsAndIllConditionedHessian) {
  // rows scaled by 1e-3..1e3 (the violation choice must be row-norm scaled) and a
  // Hessian with condition number ~1e6
  for (int seed = 0; seed < 15; ++seed) {
    std::mt19937 rng(2000 + seed);
    QpData qp = RandomFeasibleQp(rng, 20, 6, 40, {.bounds = seed % 2 == 0, .gradient_scale = 10});
    std::uniform_real_distribution<double> exponent(-3.0, 3.0);
    for (int j = 0; j < 40; ++j) {
      const double scale = std::pow(10.0, exponent(rng));
      qp.A_in.row(j) *= scale;
      qp.b_in(j) *= scale;
    }
    for (int k = 0; k < 6; ++k) {
      const double scale = std::pow(10.0, exponent(rng));
      qp.A_eq.row(k) *= scale;
      qp.b_eq(k) *= scale;
    }
    Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(qp.H);
    Eigen::VectorXd spectrum(20);
    for (int i = 0; i < 20; ++i) spectrum(i) = std::pow(10.0, -3.0 + 6.0 * i / 19.0);
    qp.H = eig.eigenvectors() * spectrum.asDiagonal() * eig.eigenvectors().transpose();
    qp.H = 0.5 * (qp.H + qp.H.transpose()).eval();
    DenseQpSolver solver;
    Eigen::VectorXd x;
    ASSERT_EQ(SolveOurs(qp, solver, x), QpStatus::kOptimal) << seed;
    const IpoptResult ref = SolveWithIpopt(qp);
    ASSERT_TRUE(ref.success) << seed;
    const double f = Objective(qp, x);
    EXPECT_LT(std::abs(f - ref.objective) / std::max(1.0, std::abs(ref.objective)), 1e-6) << seed;
    EXPECT_LE(f, ref.objective + 1e-6 * std::max(1.0, std::abs(ref.objective))) << seed;
    EXPECT_LT(MaxViolation(qp, x), 1e-8 * 1e3) << seed;  // unscaled rows reach 1e3
    // scaled violation: every row within the solver's absolute tolerance
    Eigen::VectorXd scaled = (qp.A_in * x - qp.b_in).cwiseQuotient(qp.A_in.rowwise().norm());
    EXPECT_GT(scaled.minCoeff(), -1e-9) << seed;
  }
}

TEST(DenseQpVsIpopt, RandomLarge) {
  const SizeCase cases[] = {{150, 40, 300, false}, {200, 60, 400, true}, {250, 100, 300, false},
                            {300, 80, 500, false}, {180, 90, 360, true}, {300, 150, 300, true}};
  int seed = 0;
  for (const SizeCase& c : cases) {
    std::mt19937 rng(9000 + seed);
    RandomQpOptions options;
    options.bounds = c.bounds;
    options.gradient_scale = 10.0;
    const int active = CompareWithIpopt(RandomFeasibleQp(rng, c.n, c.n_eq, c.n_in, options), "large", seed);
    EXPECT_GT(active, 10) << seed;
    ++seed;
  }
}

// ---------------------------------------------------------------- degenerate

// Builds a QP whose unique optimum x* and active rows are known by construction:
// g = -H x* + A_act' lambda with lambda > 0 on the chosen active rows.
QpData ProblemWithKnownOptimum(std::mt19937& rng, int n, int n_active, int n_slack_rows, Eigen::VectorXd* x_star) {
  std::normal_distribution<double> normal;
  std::uniform_real_distribution<double> uniform(0.1, 1.0);
  QpData qp = testing::RandomFeasibleQp(rng, n, 0, 0);
  *x_star = Eigen::VectorXd::NullaryExpr(n, [&] { return normal(rng); });
  qp.A_in = Eigen::MatrixXd::NullaryExpr(n_active + n_slack_rows, n, [&] { return normal(rng); });
  qp.b_in = qp.A_in * *x_star;
  qp.b_in.tail(n_slack_rows).array() -= 1.0;
  Eigen::VectorXd lambda = Eigen::VectorXd::Zero(n_active + n_slack_rows);
  for (int j = 0; j < n_active; ++j) lambda(j) = uniform(rng);
  qp.g = -qp.H * *x_star + qp.A_in.transpose() * lambda;
  return qp;
}

TEST(DenseQpDegenerate, DuplicateAndScaledDuplicateRows) {
  for (int seed = 0; seed < 10; ++seed) {
    std::mt19937 rng(300 + seed);
    Eigen::VectorXd x_star;
    QpData qp = ProblemWithKnownOptimum(rng, 12, 6, 8, &x_star);
    // every row three times: as is, scaled by 10, and scaled by 1e-3
    const Eigen::MatrixXd A = qp.A_in;
    const Eigen::VectorXd b = qp.b_in;
    qp.A_in.resize(3 * A.rows(), A.cols());
    qp.A_in << A, 10.0 * A, 1e-3 * A;
    qp.b_in.resize(3 * b.size());
    qp.b_in << b, 10.0 * b, 1e-3 * b;
    DenseQpSolver solver;
    Eigen::VectorXd x;
    ASSERT_EQ(SolveOurs(qp, solver, x), QpStatus::kOptimal) << seed;
    EXPECT_LT((x - x_star).norm(), 1e-8 * (1 + x_star.norm())) << seed;
    EXPECT_LT(MaxViolation(qp, x), 1e-9);
    ExpectKkt(qp, solver, x);
  }
}

TEST(DenseQpDegenerate, DependentEqualitiesConsistent) {
  for (int seed = 0; seed < 10; ++seed) {
    std::mt19937 rng(400 + seed);
    QpData qp = RandomFeasibleQp(rng, 20, 6, 30);
    const QpData independent = qp;
    // append a duplicate, a combination, and a zero row with zero right-hand side
    const int m = 6;
    qp.A_eq.conservativeResize(m + 3, Eigen::NoChange);
    qp.b_eq.conservativeResize(m + 3);
    qp.A_eq.row(m) = qp.A_eq.row(1);
    qp.b_eq(m) = qp.b_eq(1);
    qp.A_eq.row(m + 1) = 2.0 * qp.A_eq.row(0) - 0.5 * qp.A_eq.row(3);
    qp.b_eq(m + 1) = 2.0 * qp.b_eq(0) - 0.5 * qp.b_eq(3);
    qp.A_eq.row(m + 2).setZero();
    qp.b_eq(m + 2) = 0.0;
    DenseQpSolver solver;
    Eigen::VectorXd x;
    ASSERT_EQ(SolveOurs(qp, solver, x), QpStatus::kOptimal) << seed;
    const IpoptResult ref = SolveWithIpopt(independent);
    ASSERT_TRUE(ref.success);
    EXPECT_LT(std::abs(solver.objective() - ref.objective) / std::max(1.0, std::abs(ref.objective)), 1e-6);
    EXPECT_LT(MaxViolation(qp, x), 1e-8);
    ExpectKkt(qp, solver, x);
  }
}

TEST(DenseQpDegenerate, DependentEqualitiesInconsistentAreInfeasible) {
  std::mt19937 rng(77);
  QpData qp = RandomFeasibleQp(rng, 10, 4, 5);
  qp.A_eq.conservativeResize(5, Eigen::NoChange);
  qp.b_eq.conservativeResize(5);
  qp.A_eq.row(4) = qp.A_eq.row(0) + qp.A_eq.row(2);
  qp.b_eq(4) = qp.b_eq(0) + qp.b_eq(2) + 1e-3;
  DenseQpSolver solver;
  Eigen::VectorXd x;
  EXPECT_EQ(SolveOurs(qp, solver, x), QpStatus::kInfeasible);
}

TEST(DenseQpDegenerate, MoreActiveRowsThanVariablesAtTheOptimum) {
  // a degenerate vertex: 2n rows pass through x*, n of them carry positive multipliers
  for (int seed = 0; seed < 10; ++seed) {
    std::mt19937 rng(500 + seed);
    std::normal_distribution<double> normal;
    const int n = 8;
    Eigen::VectorXd x_star;
    QpData qp = ProblemWithKnownOptimum(rng, n, n, 0, &x_star);
    Eigen::MatrixXd extra = Eigen::MatrixXd::NullaryExpr(n, n, [&] { return normal(rng); });
    qp.A_in.conservativeResize(2 * n, Eigen::NoChange);
    qp.A_in.bottomRows(n) = extra;
    qp.b_in.conservativeResize(2 * n);
    qp.b_in.tail(n) = extra * x_star;
    // the extra rows pass through x*, so x* stays feasible, and the certificate built
    // from the first n rows (with zero multipliers on the extra ones) keeps it optimal
    DenseQpSolver solver;
    Eigen::VectorXd x;
    ASSERT_EQ(SolveOurs(qp, solver, x), QpStatus::kOptimal) << seed;
    EXPECT_LT((x - x_star).norm(), 1e-7 * (1 + x_star.norm())) << seed;
    EXPECT_LT(MaxViolation(qp, x), 1e-8);
    ExpectKkt(qp, solver, x);
  }
}

TEST(DenseQpDegenerate, ZeroRowsAndInfiniteRhs) {
  QpData qp = Empty(2);
  qp.g << -1.0, -1.0;
  qp.A_in.resize(3, 2);
  qp.A_in << 0, 0, -1, 0, 0, -1;
  qp.b_in.resize(3);
  qp.b_in << -1.0, -kInf, -0.5;  // 0 >= -1 (void), row ignored, x2 <= 0.5
  DenseQpSolver solver;
  Eigen::VectorXd x;
  ASSERT_EQ(SolveOurs(qp, solver, x), QpStatus::kOptimal);
  EXPECT_NEAR(x(0), 1.0, 1e-14);
  EXPECT_NEAR(x(1), 0.5, 1e-14);
  qp.b_in(0) = 1.0;  // 0 >= 1
  EXPECT_EQ(SolveOurs(qp, solver, x), QpStatus::kInfeasible);
}

// ---------------------------------------------------------------- infeasible

TEST(DenseQpInfeasible, OpposingHalfspaces) {
  std::mt19937 rng(11);
  for (int seed = 0; seed < 10; ++seed) {
    QpData qp = RandomFeasibleQp(rng, 6, 1, 6);
    // a'x >= 1 and -a'x >= 0 cannot both hold
    qp.A_in.conservativeResize(8, Eigen::NoChange);
    qp.b_in.conservativeResize(8);
    qp.A_in.row(6) = qp.A_in.row(0);
    qp.A_in.row(7) = -qp.A_in.row(0);
    qp.b_in(6) = qp.A_in.row(0).norm();
    qp.b_in(7) = 0.0;
    DenseQpSolver solver;
    Eigen::VectorXd x;
    EXPECT_EQ(SolveOurs(qp, solver, x), QpStatus::kInfeasible) << seed;
  }
}

TEST(DenseQpInfeasible, SimplexOutsideBox) {
  // sum x = 10 with 0 <= x <= 1 and n = 5 is infeasible; once via bounds, once via rows
  QpData qp = Empty(5);
  qp.A_eq = Eigen::MatrixXd::Ones(1, 5);
  qp.b_eq = Eigen::VectorXd::Constant(1, 10.0);
  qp.lb = Eigen::VectorXd::Zero(5);
  qp.ub = Eigen::VectorXd::Ones(5);
  DenseQpSolver solver;
  Eigen::VectorXd x;
  EXPECT_EQ(SolveOurs(qp, solver, x), QpStatus::kInfeasible);
  QpData rows = Empty(5);
  rows.A_eq = qp.A_eq;
  rows.b_eq = qp.b_eq;
  rows.A_in.resize(10, 5);
  rows.A_in << Eigen::MatrixXd::Identity(5, 5), -Eigen::MatrixXd::Identity(5, 5);
  rows.b_in.resize(10);
  rows.b_in << Eigen::VectorXd::Zero(5), -Eigen::VectorXd::Ones(5);
  EXPECT_EQ(SolveOurs(rows, solver, x), QpStatus::kInfeasible);
  // and with sum x = 4.5 both are feasible: x = 0.9 each (symmetry + strict convexity)
  rows.b_eq(0) = 4.5;
  ASSERT_EQ(SolveOurs(rows, solver, x), QpStatus::kOptimal);
  EXPECT_LT((x - Eigen::VectorXd::Constant(5, 0.9)).norm(), 1e-12);
}

TEST(DenseQpInfeasible, RandomInfeasibleSystems) {
  // rows built so that a positive combination of them reads 0 >= positive
  for (int seed = 0; seed < 20; ++seed) {
    std::mt19937 rng(600 + seed);
    std::normal_distribution<double> normal;
    std::uniform_real_distribution<double> uniform(0.1, 1.0);
    QpData qp = RandomFeasibleQp(rng, 15, 3, 20);
    Eigen::VectorXd w = Eigen::VectorXd::NullaryExpr(20, [&] { return uniform(rng); });
    // last row = -(sum of w_j a_j)/w_last, rhs makes the combination 0 >= 1
    qp.A_in.row(19) = -(w.head(19).transpose() * qp.A_in.topRows(19)) / w(19);
    qp.b_in(19) = (1.0 - w.head(19).dot(qp.b_in.head(19))) / w(19);
    DenseQpSolver solver;
    Eigen::VectorXd x;
    EXPECT_EQ(SolveOurs(qp, solver, x), QpStatus::kInfeasible) << seed;
  }
}

// ---------------------------------------------------------------- Hessian / input

TEST(DenseQpHessian, IndefiniteAndSingularAreNonConvex) {
  QpData qp = Empty(3);
  qp.H << 1, 0, 0, 0, -1, 0, 0, 0, 1;
  DenseQpSolver solver;
  Eigen::VectorXd x;
  EXPECT_EQ(SolveOurs(qp, solver, x), QpStatus::kNonConvex);
  EXPECT_FALSE(solver.hessian_factorized());
  qp.H << 1, 1, 0, 1, 1, 0, 0, 0, 1;  // singular PSD
  EXPECT_EQ(SolveOurs(qp, solver, x), QpStatus::kNonConvex);
  qp.H = 1e-20 * Eigen::MatrixXd::Identity(3, 3);
  qp.H(0, 0) = 1.0;  // PD in exact arithmetic but condition 1e20
  EXPECT_EQ(SolveOurs(qp, solver, x), QpStatus::kNonConvex);
  qp.H = Eigen::MatrixXd::Identity(3, 3);
  EXPECT_EQ(SolveOurs(qp, solver, x), QpStatus::kOptimal);
}

TEST(DenseQpInput, InvalidInputsAreRejected) {
  QpData qp = Empty(3);
  qp.A_in = Eigen::MatrixXd::Identity(3, 3);
  qp.b_in = Eigen::VectorXd::Zero(3);
  DenseQpSolver solver;
  Eigen::VectorXd x;
  ASSERT_EQ(SolveOurs(qp, solver, x), QpStatus::kOptimal);

  Eigen::VectorXd g = qp.g;
  g(1) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(solver.Solve(g, qp.A_eq, qp.b_eq, qp.A_in, qp.b_in, x), QpStatus::kInvalidInput);
  Eigen::MatrixXd A = qp.A_in;
  A(2, 0) = kInf;
  EXPECT_EQ(solver.Solve(qp.g, qp.A_eq, qp.b_eq, A, qp.b_in, x), QpStatus::kInvalidInput);
  EXPECT_EQ(solver.Solve(qp.g, qp.A_eq, qp.b_eq, qp.A_in.topRows(2), qp.b_in.head(2), x), QpStatus::kInvalidInput);
  EXPECT_EQ(solver.Solve(Eigen::VectorXd::Zero(4), qp.A_eq, qp.b_eq, qp.A_in, qp.b_in, x), QpStatus::kInvalidInput);
  const Eigen::VectorXd lb = Eigen::VectorXd::Ones(3), ub = Eigen::VectorXd::Zero(3);
  EXPECT_EQ(solver.Solve(qp.g, qp.A_eq, qp.b_eq, qp.A_in, qp.b_in, lb, ub, x), QpStatus::kInvalidInput);
  const int bad_id[] = {3};  // a bound id, but no bounds are passed
  solver.SetWarmStart(bad_id);
  EXPECT_EQ(solver.Solve(qp.g, qp.A_eq, qp.b_eq, qp.A_in, qp.b_in, x), QpStatus::kInvalidInput);
  Eigen::MatrixXd H = Eigen::MatrixXd::Identity(3, 3);
  H(0, 1) = 0.5;  // not symmetric
  EXPECT_FALSE(solver.FactorizeHessian(H));
  EXPECT_EQ(solver.Solve(qp.g, qp.A_eq, qp.b_eq, qp.A_in, qp.b_in, x), QpStatus::kInvalidInput);
  EXPECT_THROW(solver.Configure(0, 0, 0), std::invalid_argument);
  // a valid call afterwards still works
  ASSERT_TRUE(solver.FactorizeHessian(Eigen::MatrixXd::Identity(3, 3)));
  EXPECT_EQ(solver.Solve(qp.g, qp.A_eq, qp.b_eq, qp.A_in, qp.b_in, x), QpStatus::kOptimal);
}

TEST(DenseQpLimits, IterationLimitIsReported) {
  std::mt19937 rng(42);
  QpData qp = RandomFeasibleQp(rng, 30, 5, 60, {.gradient_scale = 30.0});
  DenseQpSolver solver;
  Eigen::VectorXd x;
  ASSERT_EQ(SolveOurs(qp, solver, x), QpStatus::kOptimal);
  const int needed = solver.iterations();
  ASSERT_GT(needed, 3);
  QpSettings settings;
  settings.max_iterations = needed / 2;
  EXPECT_EQ(SolveOurs(qp, solver, x, settings), QpStatus::kIterationLimit);
  EXPECT_LE(solver.iterations(), needed / 2);
}

// ---------------------------------------------------------------- warm start, reuse

TEST(DenseQpWarmStart, SameOptimumInFewerIterations) {
  int strictly_fewer = 0;
  for (int seed = 0; seed < 20; ++seed) {
    std::mt19937 rng(700 + seed);
    QpData qp = RandomFeasibleQp(rng, 30, 18, 40, {.bounds = seed % 2 == 0, .gradient_scale = 10});
    DenseQpSolver solver;
    Eigen::VectorXd x_cold, x_warm;
    ASSERT_EQ(SolveOurs(qp, solver, x_cold), QpStatus::kOptimal);
    const int cold_iterations = solver.iterations();
    const std::vector<int> active(solver.active_set().begin(), solver.active_set().end());
    // slightly perturbed gradient, as in consecutive control ticks
    std::normal_distribution<double> normal(0.0, 1e-3);
    for (int i = 0; i < qp.n(); ++i) qp.g(i) += normal(rng);
    ASSERT_EQ(SolveOurs(qp, solver, x_cold), QpStatus::kOptimal);
    const int cold_perturbed = solver.iterations();
    solver.SetWarmStart(active);
    const QpStatus status = qp.lb.size() > 0
                                ? solver.Solve(qp.g, qp.A_eq, qp.b_eq, qp.A_in, qp.b_in, qp.lb, qp.ub, x_warm)
                                : solver.Solve(qp.g, qp.A_eq, qp.b_eq, qp.A_in, qp.b_in, x_warm);
    ASSERT_EQ(status, QpStatus::kOptimal);
    EXPECT_LT((x_warm - x_cold).norm(), 1e-9 * (1 + x_cold.norm())) << seed;
    EXPECT_LE(solver.iterations(), cold_perturbed) << seed;
    if (cold_iterations > 0 && solver.iterations() < cold_perturbed) ++strictly_fewer;
    ExpectKkt(qp, solver, x_warm);
  }
  EXPECT_GE(strictly_fewer, 18);
}

TEST(DenseQpWarmStart, WrongGuessStillOptimal) {
  for (int seed = 0; seed < 20; ++seed) {
    std::mt19937 rng(800 + seed);
    QpData qp = RandomFeasibleQp(rng, 20, 5, 40, {.bounds = true});
    DenseQpSolver solver;
    Eigen::VectorXd x_cold, x_warm;
    ASSERT_EQ(SolveOurs(qp, solver, x_cold), QpStatus::kOptimal);
    std::vector<int> guess;
    std::uniform_int_distribution<int> id(0, 40 + 2 * 20 - 1);
    for (int k = 0; k < 15; ++k) guess.push_back(id(rng));  // duplicates allowed
    solver.SetWarmStart(guess);
    ASSERT_EQ(solver.Solve(qp.g, qp.A_eq, qp.b_eq, qp.A_in, qp.b_in, qp.lb, qp.ub, x_warm), QpStatus::kOptimal) << seed;
    EXPECT_LT((x_warm - x_cold).norm(), 1e-9 * (1 + x_cold.norm())) << seed;
    ExpectKkt(qp, solver, x_warm);
  }
}

TEST(DenseQpWarmStart, FromPreviousSolveSetting) {
  std::mt19937 rng(900);
  QpData qp = RandomFeasibleQp(rng, 30, 18, 40, {.gradient_scale = 10});
  QpSettings settings;
  settings.warm_start_from_previous = true;
  DenseQpSolver solver;
  Eigen::VectorXd x1, x2;
  ASSERT_EQ(SolveOurs(qp, solver, x1, settings), QpStatus::kOptimal);
  ASSERT_GT(solver.iterations(), 0);
  ASSERT_EQ(solver.Solve(qp.g, qp.A_eq, qp.b_eq, qp.A_in, qp.b_in, x2), QpStatus::kOptimal);
  EXPECT_EQ(solver.iterations(), 0);  // the previous active set is already optimal
  EXPECT_LT((x1 - x2).norm(), 1e-10 * (1 + x1.norm()));
}

TEST(DenseQpWarmStart, ReusedPrefixFollowsChangedRows) {
  // warm_start_from_previous keeps the previous factorisation for the unchanged
  // leading active rows; every kind of change between solves must give the answer of
  // a fresh cold solve
  std::mt19937 rng(910);
  QpData qp = RandomFeasibleQp(rng, 30, 10, 50, {.bounds = true, .gradient_scale = 15});
  QpSettings settings;
  settings.warm_start_from_previous = true;
  DenseQpSolver warm, fresh;
  Eigen::VectorXd x_warm, x_fresh;
  ASSERT_EQ(SolveOurs(qp, warm, x_warm, settings), QpStatus::kOptimal);
  std::normal_distribution<double> normal;
  for (int step = 0; step < 30; ++step) {
    const std::vector<int> active(warm.active_set().begin(), warm.active_set().end());
    switch (step % 5) {
      case 0:  // new gradient only
        for (int i = 0; i < qp.n(); ++i) qp.g(i) += 0.3 * normal(rng);
        break;
      case 1:  // an active row moves (its normal changes)
        for (int id : active) {
          if (id < 50) {
            qp.A_in.row(id) += 0.05 * Eigen::RowVectorXd::NullaryExpr(30, [&] { return normal(rng); });
            break;
          }
        }
        break;
      case 2:  // right-hand sides only
        for (int j = 0; j < 50; ++j) qp.b_in(j) -= 0.02 * std::abs(normal(rng));
        break;
      case 3:  // an equality row changes
        qp.A_eq(step % 10, step % 30) += 0.1;
        break;
      case 4:  // bounds move
        qp.lb.array() -= 0.01;
        qp.ub.array() += 0.01;
        break;
    }
    // keep feasibility: shift the inequalities to hold at a point of the new eq set
    const Eigen::VectorXd x_f = qp.A_eq.completeOrthogonalDecomposition().solve(qp.b_eq);
    qp.b_in = qp.b_in.cwiseMin(qp.A_in * x_f);
    qp.lb = qp.lb.cwiseMin(x_f);
    qp.ub = qp.ub.cwiseMax(x_f);
    ASSERT_EQ(warm.Solve(qp.g, qp.A_eq, qp.b_eq, qp.A_in, qp.b_in, qp.lb, qp.ub, x_warm), QpStatus::kOptimal) << step;
    ASSERT_EQ(SolveOurs(qp, fresh, x_fresh), QpStatus::kOptimal) << step;
    EXPECT_LT((x_warm - x_fresh).norm(), 1e-9 * (1 + x_fresh.norm())) << step;
    EXPECT_LT(MaxViolation(qp, x_warm), 1e-9) << step;
    ExpectKkt(qp, warm, x_warm);
  }
}

// ---------------------------------------------------------------- sparsity pattern

TEST(DenseQpSparsity, DeclaredPatternGivesTheScanningResult) {
  std::mt19937 rng(11);
  int optimal = 0;
  for (int trial = 0; trial < 20; ++trial) {
    const int n = 30, m = 40;
    QpData qp = RandomFeasibleQp(rng, n, 2, m, {.bounds = true});
    // sparse rows: keep 4 random entries per row; the declared pattern also holds a few
    // columns whose entries are zero (a structural superset, as the motion problem has)
    std::vector<int> row_ptr{0}, cols;
    std::uniform_int_distribution<int> col(0, n - 1);
    for (int j = 0; j < m; ++j) {
      std::vector<char> keep(n, 0), declared(n, 0);
      for (int k = 0; k < 4; ++k) keep[col(rng)] = declared[col(rng)] = 1;
      for (int c = 0; c < n; ++c) {
        if (!keep[c]) qp.A_in(j, c) = 0.0;
        if (keep[c] || declared[c]) cols.push_back(c);
      }
      row_ptr.push_back(static_cast<int>(cols.size()));
    }
    // the feasible point of the generator no longer applies: loosen the rows
    qp.b_in.array() -= 10.0;
    DenseQpSolver scanning, declared;
    Eigen::VectorXd x_scan, x_declared;
    const QpStatus s_scan = SolveOurs(qp, scanning, x_scan);
    declared.Configure(n, 2, m);
    ASSERT_TRUE(declared.FactorizeHessian(qp.H));
    declared.SetInequalitySparsity(row_ptr, cols);
    const QpStatus s_declared = declared.Solve(qp.g, qp.A_eq, qp.b_eq, qp.A_in, qp.b_in, qp.lb, qp.ub, x_declared);
    ASSERT_EQ(s_scan, s_declared);
    if (s_scan != QpStatus::kOptimal) continue;
    ++optimal;
    EXPECT_GT(declared.active_set().size(), 0u);
    EXPECT_LT((x_scan - x_declared).cwiseAbs().maxCoeff(), 1e-9 * (1 + x_scan.cwiseAbs().maxCoeff()));
    ExpectKkt(qp, declared, x_declared);
  }
  EXPECT_GE(optimal, 15);
}

TEST(DenseQpSparsity, MalformedPatternsThrowAndEmptyGoesBackToScanning) {
  DenseQpSolver solver;
  solver.Configure(3, 0, 2);
  const std::vector<int> ptr{0, 2, 3};
  EXPECT_THROW(solver.SetInequalitySparsity(ptr, std::vector<int>{0, 3, 1}), std::invalid_argument);
  EXPECT_THROW(solver.SetInequalitySparsity(ptr, std::vector<int>{1, 1, 2}), std::invalid_argument);
  EXPECT_THROW(solver.SetInequalitySparsity(ptr, std::vector<int>{0, 1}), std::invalid_argument);
  EXPECT_THROW(solver.SetInequalitySparsity(std::vector<int>{0, 4, 3}, std::vector<int>{0, 1, 2}),
               std::invalid_argument);
  EXPECT_NO_THROW(solver.SetInequalitySparsity(ptr, std::vector<int>{0, 2, 1}));
  EXPECT_NO_THROW(solver.SetInequalitySparsity({}, {}));
  // scanning again: a row outside the old pattern counts
  Eigen::MatrixXd A(2, 3);
  A << 0, 1, 0, 1, 0, 0;
  Eigen::VectorXd b(2), x;
  b << 1, 1;
  ASSERT_TRUE(solver.FactorizeHessian(Eigen::MatrixXd::Identity(3, 3)));
  ASSERT_EQ(solver.Solve(Eigen::VectorXd::Zero(3), Eigen::MatrixXd(0, 3), Eigen::VectorXd(0), A, b, x),
            QpStatus::kOptimal);
  EXPECT_NEAR(x(0), 1.0, 1e-12);
  EXPECT_NEAR(x(1), 1.0, 1e-12);
}

TEST(DenseQpReuse, FactorizationReuseGivesIdenticalResults) {
  std::mt19937 rng(1234);
  QpData qp = RandomFeasibleQp(rng, 40, 10, 60, {.bounds = true});
  DenseQpSolver reused, fresh;
  reused.Configure(40, 10, 60);
  fresh.Configure(40, 10, 60);
  ASSERT_TRUE(reused.FactorizeHessian(qp.H));
  std::normal_distribution<double> normal;
  for (int k = 0; k < 10; ++k) {
    for (int i = 0; i < qp.n(); ++i) qp.g(i) = 5.0 * normal(rng);
    for (int j = 0; j < qp.b_in.size(); ++j) qp.b_in(j) -= 0.01 * std::abs(normal(rng));
    Eigen::VectorXd x_reused, x_fresh;
    ASSERT_EQ(reused.Solve(qp.g, qp.A_eq, qp.b_eq, qp.A_in, qp.b_in, qp.lb, qp.ub, x_reused), QpStatus::kOptimal);
    ASSERT_TRUE(fresh.FactorizeHessian(qp.H));
    ASSERT_EQ(fresh.Solve(qp.g, qp.A_eq, qp.b_eq, qp.A_in, qp.b_in, qp.lb, qp.ub, x_fresh), QpStatus::kOptimal);
    // same arithmetic in the same order: bitwise identical
    EXPECT_EQ(x_reused, x_fresh) << k;
    EXPECT_EQ(reused.iterations(), fresh.iterations());
    EXPECT_EQ(reused.objective(), fresh.objective());
  }
  // and the convenience overload factorises the given H itself
  Eigen::VectorXd x_conv, x_reused;
  ASSERT_EQ(fresh.Solve(qp.H, qp.g, qp.A_eq, qp.b_eq, qp.A_in, qp.b_in, x_conv), QpStatus::kOptimal);
  ASSERT_EQ(reused.Solve(qp.g, qp.A_eq, qp.b_eq, qp.A_in, qp.b_in, x_reused), QpStatus::kOptimal);
  EXPECT_EQ(x_conv, x_reused);
}

TEST(DenseQpReuse, EqualityCacheFollowsChangesOfAeqAndBeq) {
  // the solver caches the equality factorisation keyed on (H, A_eq): every change of
  // A_eq, b_eq or H must still give the fresh answer
  std::mt19937 rng(4321);
  QpData qp = RandomFeasibleQp(rng, 25, 8, 40, {.gradient_scale = 10});
  DenseQpSolver cached, fresh;
  cached.Configure(25, 8, 40);
  ASSERT_TRUE(cached.FactorizeHessian(qp.H));
  std::normal_distribution<double> normal;
  for (int k = 0; k < 12; ++k) {
    if (k % 3 == 1) qp.A_eq(k % 8, k % 25) += 0.5;  // same shape, new rows
    if (k % 3 == 2) qp.b_eq(k % 8) += 0.1 * normal(rng);
    if (k == 9) {
      qp.H += 0.3 * Eigen::MatrixXd::Identity(25, 25);
      ASSERT_TRUE(cached.FactorizeHessian(qp.H));
    }
    // keep the problem feasible: the inequalities hold around a point of the new eq set
    const Eigen::VectorXd x_f = qp.A_eq.completeOrthogonalDecomposition().solve(qp.b_eq);
    qp.b_in = qp.A_in * x_f - Eigen::VectorXd::Constant(40, 0.2);
    Eigen::VectorXd x_cached, x_fresh;
    ASSERT_EQ(cached.Solve(qp.g, qp.A_eq, qp.b_eq, qp.A_in, qp.b_in, x_cached), QpStatus::kOptimal) << k;
    ASSERT_EQ(SolveOurs(qp, fresh, x_fresh), QpStatus::kOptimal) << k;
    EXPECT_EQ(x_cached, x_fresh) << k;
    EXPECT_LT(MaxViolation(qp, x_cached), 1e-9) << k;
  }
}

}  // namespace
}  // namespace stride::qp
