// WBC rigid-body quantities against MuJoCo's inverse dynamics of the simulation scene,
// a closed-form rigid-rotation case, and position finite differences (Jdot u).
#include "wbc/wbc_dynamics.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include "wbc/wbc_test_util.h"

namespace stride::wbc {
namespace {

using testing_util::State;

class WbcDynamicsTest : public ::testing::Test {
 protected:
  model::RobotModel model_{testing_util::RobotPath()};
  model::RobotData data_{model_};
  WbcDynamics dyn_;

  void Compute(const State& s, const WbcDynamicsOptions& options = {}) {
    ComputeWbcDynamics(model_, data_, s.base, s.q, s.qd, options, dyn_);
  }

  // positions of the feet and the CoM at q (+) t u (the path along which Jdot u is defined)
  void PositionsAlongPath(const State& s, double t, std::array<Eigen::Vector3d, 4>& feet, Eigen::Vector3d& com) {
    model::SetState(model_, data_, s.base, s.q, s.qd);
    mjData* d = data_.mj();
    mj_integratePos(model_.mj(), d->qpos, d->qvel, t);
    mj_kinematics(model_.mj(), d);
    mj_comPos(model_.mj(), d);
    for (int leg = 0; leg < 4; ++leg) feet[leg] = model::FootPosition(model_, data_, leg);
    com = Eigen::Map<const Eigen::Vector3d>(d->subtree_com + 3 * model_.base_body());
  }
};

TEST_F(WbcDynamicsTest, MassMatrixAndBiasMatchMujocoInverseDynamics) {
  testing_util::Scene scene;
  for (int i = 0; i < scene.m()->nv; ++i) scene.m()->dof_frictionloss[i] = 0.0;
  std::mt19937 rng(3);
  std::normal_distribution<double> normal;
  for (unsigned seed = 1; seed <= 5; ++seed) {
    State s = testing_util::PerturbedState(model_, seed, 1.0);
    s.base.p_world_base.z() += 0.2;  // no floor contact
    Compute(s);
    scene.SetState(s);
    model::Vector18 qacc;
    for (int i = 0; i < 18; ++i) qacc[i] = 5.0 * normal(rng);
    Eigen::Map<model::Vector18>(scene.d()->qacc) = qacc;
    mj_inverse(scene.m(), scene.d());
    ASSERT_EQ(scene.d()->ncon, 0);
    const model::Vector18 expected = Eigen::Map<const model::Vector18>(scene.d()->qfrc_inverse);
    const model::Vector18 ours = dyn_.M * qacc + dyn_.h;
    EXPECT_LT((ours - expected).norm(), 1e-8 * (1.0 + expected.norm())) << seed;
    EXPECT_LT((dyn_.M - dyn_.M.transpose()).norm(), 1e-12);
  }
}

TEST_F(WbcDynamicsTest, DampingCompensationIsOptional) {
  const State s = testing_util::PerturbedState(model_, 4, 1.0);
  WbcDynamicsOptions with, without;
  without.compensate_joint_damping = false;
  Compute(s, with);
  const model::Vector18 h_with = dyn_.h;
  Compute(s, without);
  const model::Vector18 damping = Eigen::Map<const model::Vector18>(model_.mj()->dof_damping);
  EXPECT_GT(damping.tail<12>().minCoeff(), 0.0);
  EXPECT_LT((h_with - dyn_.h - damping.cwiseProduct(dyn_.u)).norm(), 1e-12);
}

TEST_F(WbcDynamicsTest, JdotUIsCentripetalForRigidBaseRotation) {
  // joints locked, base translating and spinning with constant (v, omega_base):
  // every point fixed in the base accelerates with R (omega x (omega x r_base))
  State s = testing_util::PerturbedState(model_, 8, 0.0);
  s.base.v_world_base = {0.4, -0.3, 0.1};
  s.base.omega_base = {0.7, -1.1, 2.0};
  Compute(s);
  const Eigen::Matrix3d R = dyn_.R_world_base;
  const Eigen::Vector3d w = s.base.omega_base;
  for (int leg = 0; leg < 4; ++leg) {
    const Eigen::Vector3d r_base = R.transpose() * (dyn_.p_world_foot[leg] - s.base.p_world_base);
    const Eigen::Vector3d expected = R * w.cross(w.cross(r_base));
    EXPECT_LT((dyn_.jdot_u_world_foot[leg] - expected).norm(), 1e-6) << leg;
  }
  const Eigen::Vector3d r_com = R.transpose() * (dyn_.p_world_com - s.base.p_world_base);
  EXPECT_LT((dyn_.jdot_u_world_com - R * w.cross(w.cross(r_com))).norm(), 1e-6);
}

TEST_F(WbcDynamicsTest, JdotUAndJacobiansMatchPositionDifferences) {
  for (unsigned seed = 1; seed <= 5; ++seed) {
    const State s = testing_util::PerturbedState(model_, seed, 1.0);
    Compute(s);
    const WbcDynamics nominal = dyn_;
    const double t = 1e-4;
    std::array<Eigen::Vector3d, 4> fp, f0, fm;
    Eigen::Vector3d cp, c0, cm;
    PositionsAlongPath(s, t, fp, cp);
    PositionsAlongPath(s, 0.0, f0, c0);
    PositionsAlongPath(s, -t, fm, cm);
    for (int leg = 0; leg < 4; ++leg) {
      const Eigen::Vector3d accel = (fp[leg] - 2.0 * f0[leg] + fm[leg]) / (t * t);
      const Eigen::Vector3d velocity = (fp[leg] - fm[leg]) / (2.0 * t);
      EXPECT_LT((nominal.jdot_u_world_foot[leg] - accel).norm(), 1e-3 * (1 + accel.norm())) << seed << " " << leg;
      EXPECT_LT((nominal.v_world_foot[leg] - velocity).norm(), 1e-6) << seed << " " << leg;
      EXPECT_GT(nominal.jdot_u_world_foot[leg].norm(), 0.1);  // the case is not trivial
    }
    EXPECT_LT((nominal.jdot_u_world_com - (cp - 2.0 * c0 + cm) / (t * t)).norm(), 1e-3);
    EXPECT_LT((nominal.v_world_com - (cp - cm) / (2.0 * t)).norm(), 1e-6);
    EXPECT_LT((nominal.p_world_com - c0).norm(), 1e-12);
  }
}

}  // namespace
}  // namespace stride::wbc
