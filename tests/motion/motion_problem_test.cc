// Splines, the accelerations cost of eq 4.9, and every derivative against central
// finite differences.
#include <gtest/gtest.h>

#include <limits>

#include <Eigen/Dense>
#include <random>

#include "motion/kinematic_constraint.h"
#include "motion/motion_problem.h"
#include "motion/quintic_spline.h"
#include "motion/zmp_constraint.h"
#include "motion_test_util.h"

namespace stride::motion {
namespace {

using testing::DefaultConfig;
using testing::Gait;

double RelErr(double a, double b) { return std::abs(a - b) / std::max(1.0, std::abs(b)); }

TEST(QuinticSpline, HermiteBasisInterpolatesEndStates) {
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> u(-1, 1);
  for (int trial = 0; trial < 20; ++trial) {
    const double T = 0.05 + std::abs(u(rng));
    Vector6d y;
    for (int i = 0; i < 6; ++i) y[i] = u(rng);
    const Vector6d alpha = MonomialCoefficients(T, y);
    // eq 4.3 / eq 4.6 evaluated with eta(t) at both ends
    EXPECT_NEAR(Eta(0, 0).dot(alpha), y[0], 1e-12);
    EXPECT_NEAR(Eta(0, 1).dot(alpha), y[1], 1e-12);
    EXPECT_NEAR(Eta(0, 2).dot(alpha), y[2], 1e-12);
    EXPECT_NEAR(Eta(T, 0).dot(alpha), y[3], 1e-10);
    EXPECT_NEAR(Eta(T, 1).dot(alpha), y[4], 1e-10);
    EXPECT_NEAR(Eta(T, 2).dot(alpha), y[5], 1e-9);
    for (double t : {0.1 * T, 0.5 * T, 0.9 * T}) {
      const SplineBasis b = EvaluateBasis(T, t);
      EXPECT_NEAR(b.pos.dot(y), Eta(t, 0).dot(alpha), 1e-11);
      EXPECT_NEAR(b.vel.dot(y), Eta(t, 1).dot(alpha), 1e-10);
      EXPECT_NEAR(b.acc.dot(y), Eta(t, 2).dot(alpha), 1e-9);
    }
  }
}

TEST(QuinticSpline, AccelerationCostMatchesEq49) {
  std::mt19937 rng(2);
  std::uniform_real_distribution<double> u(-1, 1);
  for (int trial = 0; trial < 20; ++trial) {
    const double T = 0.05 + std::abs(u(rng));
    Vector6d y;
    for (int i = 0; i < 6; ++i) y[i] = u(rng);
    const Vector6d alpha = MonomialCoefficients(T, y);
    const double junction = y.dot(AccelerationHessianJunction(T) * y);
    const double monomial = alpha.dot(AccelerationHessianMonomial(T) * alpha);
    // brute-force integral (Simpson, 2000 intervals)
    double simpson = 0.0;
    const int N = 2000;
    for (int i = 0; i <= N; ++i) {
      const double a = Eta(T * i / N, 2).dot(alpha);
      simpson += (i == 0 || i == N ? 1 : (i % 2 ? 4 : 2)) * a * a;
    }
    simpson *= T / N / 3.0;
    EXPECT_LT(RelErr(junction, monomial), 1e-9);
    EXPECT_LT(RelErr(junction, simpson), 1e-7);
  }
}

// random poses including pitch near +-90 deg
std::vector<Vector6d> RandomPoses(uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1, 1);
  std::vector<Vector6d> out;
  for (int i = 0; i < 30; ++i) {
    Vector6d z;
    z << 0.3 * u(rng), 0.3 * u(rng), 0.5 + 0.1 * u(rng), 3.0 * u(rng), 0.8 * u(rng), 0.8 * u(rng);
    if (i % 3 == 1) z[4] = M_PI / 2 - 1e-3 * std::abs(u(rng));
    if (i % 3 == 2) z[4] = -M_PI / 2 + 1e-3 * std::abs(u(rng));
    out.push_back(z);
  }
  return out;
}

TEST(KinematicConstraint, GradientEq431AndHessianMatchFiniteDifferences) {
  const MotionConfig cfg = DefaultConfig();
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-1, 1);
  for (const Vector6d& zeta : RandomPoses(4)) {
    for (int leg = 0; leg < 4; ++leg) {
      const Eigen::Vector3d foot(0.4 * u(rng), 0.3 * u(rng), 0.05 * u(rng));
      Vector6d g;
      Matrix6d H;
      HipFootDistanceSquared(zeta, cfg.p_com_hip[leg], foot, &g, &H);
      const double eps = 1e-6;
      for (int i = 0; i < 6; ++i) {
        Vector6d zp = zeta, zm = zeta;
        zp[i] += eps;
        zm[i] -= eps;
        Vector6d gp, gm;
        const double fd = (HipFootDistanceSquared(zp, cfg.p_com_hip[leg], foot, &gp) -
                           HipFootDistanceSquared(zm, cfg.p_com_hip[leg], foot, &gm)) /
                          (2 * eps);
        EXPECT_LT(std::abs(g[i] - fd) / std::max(1.0, std::abs(fd)), 1e-6) << "dof " << i;
        const Vector6d fdh = (gp - gm) / (2 * eps);
        for (int j = 0; j < 6; ++j) {
          EXPECT_LT(std::abs(H(j, i) - fdh[j]) / std::max(1.0, std::abs(fdh[j])), 1e-6);
        }
      }
    }
  }
}

TEST(ZmpConstraint, StaticRowIsSignedDistanceAndGradientsMatchFd) {
  ZmpModel model;
  Edge e;
  e.d = Eigen::Vector2d(0.6, -0.8);
  e.r = 0.1;
  Vector6d zeta, acc;
  zeta << 0.2, -0.1, 0.5, 0.1, 0.05, -0.02;
  acc.setZero();
  EXPECT_NEAR(ZmpRow(model, e, zeta, acc, nullptr, nullptr), 0.6 * 0.2 + 0.8 * 0.1 + 0.1, 1e-12);
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-1, 1);
  for (int trial = 0; trial < 30; ++trial) {
    for (int i = 0; i < 6; ++i) {
      zeta[i] = u(rng);
      acc[i] = 3 * u(rng);
    }
    Vector6d dz, dzdd;
    ZmpRow(model, e, zeta, acc, &dz, &dzdd);
    const Matrix6d C = ZmpCrossHessian(model, e);
    const double eps = 1e-6;
    for (int i = 0; i < 6; ++i) {
      Vector6d p = zeta, m = zeta, dzp, dzm, ddp, ddm;
      p[i] += eps;
      m[i] -= eps;
      const double fd = (ZmpRow(model, e, p, acc, &dzp, &ddp) - ZmpRow(model, e, m, acc, &dzm, &ddm)) / (2 * eps);
      EXPECT_LT(std::abs(dz[i] - fd) / std::max(1.0, std::abs(fd)), 1e-6);
      for (int j = 0; j < 6; ++j) EXPECT_NEAR(C(i, j), (ddp[j] - ddm[j]) / (2 * eps), 1e-6);
      Vector6d ap = acc, am = acc;
      ap[i] += eps;
      am[i] -= eps;
      const double fda =
          (ZmpRow(model, e, zeta, ap, nullptr, nullptr) - ZmpRow(model, e, zeta, am, nullptr, nullptr)) / (2 * eps);
      EXPECT_LT(std::abs(dzdd[i] - fda) / std::max(1.0, std::abs(fda)), 1e-6);
    }
  }
}

TEST(SupportPolygon, ContainsItsCentroidAndExcludesFarPoints) {
  const Eigen::Vector2d feet[4] = {{0.4, 0.2}, {0.4, -0.2}, {-0.3, 0.2}, {-0.35, -0.25}};
  for (int nf = 1; nf <= 4; ++nf) {
    const SupportPolygon poly = MakeSupportPolygon(feet + (4 - nf), nf, 0.02, 0.01, 0.01);
    Eigen::Vector2d c = Eigen::Vector2d::Zero();
    for (int i = 4 - nf; i < 4; ++i) c += feet[i] / nf;
    for (int e = 0; e < poly.num_edges; ++e) {
      EXPECT_GE(poly.edges[e].d.dot(c) + poly.edges[e].r, -1e-12) << nf;
      EXPECT_NEAR(poly.edges[e].d.norm(), 1.0, 1e-12);
    }
    bool excluded = false;
    for (int e = 0; e < poly.num_edges; ++e) {
      excluded |= poly.edges[e].d.dot(c + Eigen::Vector2d(1.0, 1.0)) + poly.edges[e].r < 0;
    }
    EXPECT_TRUE(excluded);
  }
}

// whole-problem derivatives at random points for every DoF set (and a flying gait)
TEST(MotionProblem, JacobianObjectiveGradientAndConstraintHessianMatchFd) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-1, 1);
  for (const std::string gait : {"trot", "flying_trot", "static_walk"}) {
    for (const DofSet dofs : {DofSet::kXy, DofSet::kXyz, DofSet::kAll}) {
      if (gait == "flying_trot" && dofs == DofSet::kXy) continue;
      MotionConfig cfg = DefaultConfig();
      cfg.dofs = dofs;
      cfg.soft_zmp_rows = 3;
      const gait::ContactSchedule s = gait::BuildContactSchedule(Gait(gait));
      const MotionInputs in = MakeSyntheticInputs(s, SyntheticOptions{});
      MotionProblem p;
      p.Setup(cfg, in);
      Eigen::VectorXd x;
      p.InitialGuess(nullptr, 0.0, &x);
      for (int i = 0; i < x.size(); ++i) x[i] += 0.05 * u(rng);
      for (int d = 3; d < p.num_active_dofs(); ++d) {  // orientations near +-90 deg pitch
        if (d == 4) {
          for (int j = 0; j < p.num_junctions(); ++j) x[(d * p.num_junctions() + j) * 3] = 1.55;
        }
      }
      const int m = p.num_inequalities(), n = p.num_variables();
      Eigen::VectorXd h(m), jac(p.jacobian_nnz()), hp(m), hm(m);
      p.EvaluateConstraints(x, &h, &jac, false);
      Eigen::MatrixXd J = Eigen::MatrixXd::Zero(m, n);
      p.ScatterJacobian(jac, &J);
      Eigen::VectorXd grad(n);
      p.ObjectiveGradient(x, &grad);
      Eigen::VectorXd lambda(m);
      for (int i = 0; i < m; ++i) lambda[i] = u(rng);
      Eigen::MatrixXd Hc = Eigen::MatrixXd::Zero(n, n);
      p.AddConstraintHessian(x, lambda, &Hc);
      const double eps = 1e-6;
      double worst_jac = 0, worst_grad = 0, worst_hess = 0;
      for (int i = 0; i < n; ++i) {
        Eigen::VectorXd xp = x, xm = x;
        xp[i] += eps;
        xm[i] -= eps;
        p.EvaluateConstraints(xp, &hp, nullptr, false);
        p.EvaluateConstraints(xm, &hm, nullptr, false);
        const Eigen::VectorXd fd = (hp - hm) / (2 * eps);
        for (int r = 0; r < m; ++r) {
          worst_jac = std::max(worst_jac, std::abs(J(r, i) - fd[r]) / std::max(1.0, std::abs(fd[r])));
        }
        // the objective is quadratic: a large central step is exact and avoids round-off
        Eigen::VectorXd xqp = x, xqm = x;
        xqp[i] += 1e-2;
        xqm[i] -= 1e-2;
        const double fdf = (p.Objective(xqp) - p.Objective(xqm)) / 2e-2;
        worst_grad = std::max(worst_grad, std::abs(grad[i] - fdf) / std::max(1.0, std::abs(fdf)));
        // Hessian of lambda' h: FD of J' lambda
        Eigen::VectorXd jp(p.jacobian_nnz()), jm(p.jacobian_nnz());
        p.EvaluateConstraints(xp, &hp, &jp, false);
        p.EvaluateConstraints(xm, &hm, &jm, false);
        Eigen::MatrixXd Jp = Eigen::MatrixXd::Zero(m, n), Jm = Eigen::MatrixXd::Zero(m, n);
        p.ScatterJacobian(jp, &Jp);
        p.ScatterJacobian(jm, &Jm);
        const Eigen::VectorXd fdh = (Jp - Jm).transpose() * lambda / (2 * eps);
        for (int r = 0; r < n; ++r) {
          worst_hess = std::max(worst_hess, std::abs(Hc(r, i) - fdh[r]) / std::max(1.0, std::abs(fdh[r])));
        }
      }
      EXPECT_LT(worst_jac, 1e-6) << gait << " " << ToString(dofs);
      EXPECT_LT(worst_grad, 1e-6) << gait << " " << ToString(dofs);
      EXPECT_LT(worst_hess, 1e-6) << gait << " " << ToString(dofs);
      EXPECT_GT(p.counts().kinematic_rows, 0);
      EXPECT_GT(p.counts().zmp_rows, 0);
    }
  }
}

TEST(MotionProblem, WeightedKinematicGradientIsWTimesExact) {
  MotionConfig cfg = DefaultConfig();
  cfg.kinematic_weights << 0, 0, 1, 0, 0.5, 1;
  const gait::ContactSchedule s = gait::BuildContactSchedule(Gait("trot"));
  MotionProblem p;
  p.Setup(cfg, MakeSyntheticInputs(s, SyntheticOptions{}));
  Eigen::VectorXd x;
  p.InitialGuess(nullptr, 0.0, &x);
  const int m = p.num_inequalities();
  Eigen::VectorXd h(m), jw(p.jacobian_nnz()), je(p.jacobian_nnz());
  p.EvaluateConstraints(x, &h, &jw, true);
  p.EvaluateConstraints(x, &h, &je, false);
  int checked = 0;
  for (int r = 0; r < m; ++r) {
    const bool kin = p.row_type(r) == RowType::kKinematicMin || p.row_type(r) == RowType::kKinematicMax;
    for (int q = p.row_ptr()[r]; q < p.row_ptr()[r + 1]; ++q) {
      // kinematic rows list 6 local-state columns per DoF in DoF order, then the slack
      const int local = q - p.row_ptr()[r];
      const double w = (kin && local < 6 * kNumDofs) ? cfg.kinematic_weights[local / 6] : 1.0;
      EXPECT_NEAR(jw[q], w * je[q], 1e-14);
      checked += kin;
    }
  }
  EXPECT_GT(checked, 0);
}

// The measured CoM -> hip vectors of the inputs replace the configured ones in every
// kinematic row (eq 4.22-4.33): a problem given them equals one configured with them,
// and differs from the configured default; a non-finite one is an input error.
TEST(MotionProblem, MeasuredComToHipVectorsReplaceTheConfiguredOnes) {
  const MotionConfig cfg = DefaultConfig();
  const gait::ContactSchedule s = gait::BuildContactSchedule(Gait("static_walk"));
  MotionInputs in = MakeSyntheticInputs(s, SyntheticOptions{});
  std::array<Eigen::Vector3d, gait::kNumLegs> measured = cfg.p_com_hip;
  for (auto& v : measured) v += Eigen::Vector3d(0.018, 0.0, 0.055);  // CoM below the base origin
  MotionConfig configured = cfg;
  configured.p_com_hip = measured;
  MotionProblem base, with_config, with_inputs;
  base.Setup(cfg, in);
  with_config.Setup(configured, in);
  in.p_com_hip = measured;
  with_inputs.Setup(cfg, in);
  Eigen::VectorXd x;
  base.InitialGuess(nullptr, 0.0, &x);
  const int m = base.num_inequalities();
  ASSERT_EQ(with_inputs.num_inequalities(), m);
  Eigen::VectorXd h0(m), h1(m), h2(m);
  base.EvaluateConstraints(x, &h0, nullptr, false);
  with_config.EvaluateConstraints(x, &h1, nullptr, false);
  with_inputs.EvaluateConstraints(x, &h2, nullptr, false);
  int kinematic = 0;
  for (int r = 0; r < m; ++r) {
    EXPECT_DOUBLE_EQ(h2[r], h1[r]) << r;
    const bool kin = base.row_type(r) == RowType::kKinematicMin || base.row_type(r) == RowType::kKinematicMax;
    if (kin) {
      ++kinematic;
      EXPECT_GT(std::abs(h2[r] - h0[r]), 1e-4) << r;
    } else {
      EXPECT_DOUBLE_EQ(h2[r], h0[r]) << r;
    }
  }
  EXPECT_GT(kinematic, 0);
  in.p_com_hip->at(2).z() = std::numeric_limits<double>::quiet_NaN();
  MotionProblem bad;
  EXPECT_THROW(bad.Setup(cfg, in), std::invalid_argument);
}

}  // namespace
}  // namespace stride::motion
