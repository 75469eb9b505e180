// Checks of a solved motion problem against independent truth: ZMP recomputed from the
// plan's pose and acceleration inside the support polygon, hip-to-foot distances
// recomputed with the rotation matrix, junction continuity of the monomial splines, and
// the Ipopt optimum.
#pragma once

#include <gtest/gtest.h>

#include <Eigen/Dense>

#include "motion/ipopt_backend.h"
#include "motion/kinematic_constraint.h"
#include "motion/sqp_solver.h"
#include "motion_test_util.h"

namespace stride::motion::testing {

inline void ExpectPhysicallyValid(const MotionProblem& p, const Eigen::VectorXd& x, const std::string& what,
                                  double tol = 1e-6) {
  const MotionConfig& cfg = p.config();
  MotionPlan plan;
  p.ExtractPlan(x, &plan);
  int zmp_checked = 0, kin_checked = 0;
  for (int r = 0; r < p.num_inequalities(); ++r) {
    Vector6d pos, vel, acc;
    plan.Evaluate(p.row_time(r), &pos, &vel, &acc);
    double slack = 0.0;
    if (p.row_softened(r)) {
      slack = x[p.row_type(r) == RowType::kZmp ? p.slack_index_zmp() : p.slack_index_kinematic()];
    }
    if (p.row_type(r) == RowType::kZmp) {
      // ZMP from eq 4.19-4.20 directly (flat plane, n = e_z)
      const Eigen::Vector3d g(0, 0, -cfg.gravity);
      const Eigen::Vector3d F = cfg.mass * (g - acc.head<3>());
      const Eigen::Vector3d Ldot(cfg.inertia.x() * acc[5], cfg.inertia.y() * acc[4], cfg.inertia.z() * acc[3]);
      const Eigen::Vector3d M = cfg.mass * pos.head<3>().cross(g - acc.head<3>()) - Ldot;
      const Eigen::Vector3d zmp = Eigen::Vector3d::UnitZ().cross(M) / F.z();
      const Edge& e = p.row_edge(r);
      const double dist = e.d.dot(zmp.head<2>()) + e.r;
      const double scale = -F.z() / (cfg.mass * cfg.gravity);  // row = dist * scale
      EXPECT_GE(dist * scale, -slack - tol) << what << " ZMP row " << r << " t " << p.row_time(r);
      ++zmp_checked;
    } else if (p.row_type(r) == RowType::kKinematicMin || p.row_type(r) == RowType::kKinematicMax) {
      const Eigen::Matrix3d R = RotationZyx(pos[3], pos[4], pos[5]);
      const double d = (pos.head<3>() + R * cfg.p_com_hip[p.row_leg(r)] - p.row_foot(r)).norm();
      if (p.row_type(r) == RowType::kKinematicMax) {
        EXPECT_LE(d * d, cfg.d_max * cfg.d_max + slack + tol) << what << " kin row " << r;
      } else {
        EXPECT_GE(d * d, cfg.d_min * cfg.d_min - slack - tol) << what << " kin row " << r;
      }
      ++kin_checked;
    }
  }
  EXPECT_GT(zmp_checked, 0) << what;
  if (cfg.kinematic_constraints) {
    EXPECT_GT(kin_checked, 0) << what;
  }
  // continuity of position, velocity and acceleration at every junction (eq 4.15 and C2)
  for (int k = 0; k + 1 < plan.num_splines(); ++k) {
    const double T = plan.junction_times[k + 1] - plan.junction_times[k];
    for (int d = 0; d < kNumDofs; ++d) {
      const Vector6d a = plan.Coefficients(k, d), b = plan.Coefficients(k + 1, d);
      for (int der = 0; der < 3; ++der) {
        EXPECT_NEAR(Eta(T, der).dot(a), Eta(0, der).dot(b), 1e-7 * (1 + 10 * der))
            << what << " junction " << k << " dof " << d << " derivative " << der;
      }
    }
  }
}

struct Compared {
  SolveResult sqp, ipopt;
};

inline Compared SolveBoth(const MotionProblem& p, const MotionConfig& cfg) {
  Compared c;
  Eigen::VectorXd x0;
  p.InitialGuess(nullptr, 0.0, &x0);
  SqpSolver sqp;
  sqp.Configure(p, cfg.sqp);
  sqp.Solve(p, x0, &c.sqp);
  SolveWithIpopt(p, x0, cfg.ipopt, &c.ipopt);
  return c;
}

inline void ExpectSqpMatchesIpopt(const Compared& c, const std::string& what) {
  EXPECT_EQ(c.sqp.status, SolveStatus::kConverged) << what << " " << ToString(c.sqp.status);
  EXPECT_EQ(c.ipopt.status, SolveStatus::kConverged) << what;
  EXPECT_LE(c.sqp.max_violation, 1e-6) << what;
  EXPECT_LE(c.ipopt.max_violation, 1e-6) << what;
  const double rel = std::abs(c.sqp.objective - c.ipopt.objective) / std::max(1e-9, std::abs(c.ipopt.objective));
  EXPECT_LT(rel, 1e-3) << what << " sqp " << c.sqp.objective << " ipopt " << c.ipopt.objective;
}

}  // namespace stride::motion::testing
