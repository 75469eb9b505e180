// The whole-body controller against independent truth: MuJoCo's forward and inverse
// dynamics of the simulation scene, closed-form statics, hand-built friction frames,
// a single constrained QP for the priority check, and foot accelerations measured by
// finite differences along MuJoCo's own accelerations.
#include "wbc/whole_body_controller.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>

#include "test_support/malloc_counter.h"
#include "wbc/wbc_test_util.h"

namespace stride::wbc {
namespace {

using testing_util::State;
constexpr std::array<bool, 4> kStand = {true, true, true, true};
constexpr std::array<bool, 4> kTrot = {true, false, false, true};  // LF + RH in stance

WbcConfig ZeroGainConfig() {
  WbcConfig c = LoadWbcConfig(std::string(STRIDE_SOURCE_DIR) + "/config/wbc/wbc.yaml");
  c.kp_com = c.kd_com = c.kp_base_orientation = c.kd_base_orientation = c.kp_swing = c.kd_swing =
      Eigen::Vector3d::Zero();
  return c;
}

WbcInput MakeInput(const State& s, const std::array<bool, 4>& stance) {
  WbcInput in;
  in.base = s.base;
  in.q = s.q;
  in.qd = s.qd;
  in.stance = stance;
  in.quat_world_base_ref = s.base.quat_world_base;
  return in;
}

class WbcTest : public ::testing::Test {
 protected:
  model::RobotModel model_{testing_util::RobotPath()};

  // MuJoCo forward dynamics of the scene with the WBC's torques (ctrl) and contact
  // forces (applied at the feet); returns qacc.
  model::Vector18 ForwardDynamics(testing_util::Scene& scene, const State& s, const WbcOutput& out,
                                  model::Vector18* applied = nullptr) {
    mjModel* m = scene.m();
    mjData* d = scene.d();
    scene.SetState(s);
    mj_kinematics(m, d);
    mj_comPos(m, d);
    mju_zero(d->qfrc_applied, m->nv);
    for (int leg = 0; leg < 4; ++leg) {
      const int site = mj_name2id(m, mjOBJ_SITE, (std::string(hal::kLegNames[leg]) + "_foot").c_str());
      const mjtNum torque[3] = {0, 0, 0};
      mj_applyFT(m, d, out.f_world_foot[leg].data(), torque, d->site_xpos + 3 * site, m->site_bodyid[site],
                 d->qfrc_applied);
    }
    for (int j = 0; j < 12; ++j) d->ctrl[j] = out.tau[j];
    mj_forward(m, d);
    EXPECT_EQ(d->ncon, 0);
    if (applied) *applied = Eigen::Map<const model::Vector18>(d->qfrc_applied);
    return Eigen::Map<const model::Vector18>(d->qacc);
  }
};

void ExpectHigherLevelsExact(const WbcOutput& out) {
  EXPECT_LT(out.levels[kEquationsOfMotion].equality_residual, 1e-6);
  EXPECT_LT(out.levels[kTorqueAndForceLimits].max_violation, 1e-6);
  EXPECT_LT(out.levels[kContactMotion].equality_residual, 1e-6);
}

TEST_F(WbcTest, TorquesReproduceAccelerationsInMujocoForwardAndInverseDynamics) {
  testing_util::Scene scene;
  for (int i = 0; i < scene.m()->nv; ++i) scene.m()->dof_frictionloss[i] = 0.0;
  WholeBodyController wbc(model_, ZeroGainConfig());
  for (const auto& stance : {kStand, kTrot}) {
    for (unsigned seed = 1; seed <= 4; ++seed) {
      State s = testing_util::PerturbedState(model_, seed, 0.5);
      s.base.p_world_base.z() += 0.3;  // feet clear of the floor: contacts are the WBC's forces
      WbcInput in = MakeInput(s, stance);
      in.a_world_com_ref = {0.5, -0.3, 0.4};
      in.domega_world_base_ref = {0.3, -0.2, 0.5};
      for (int leg = 0; leg < 4; ++leg) in.a_world_foot_ref[leg] = {0.5, 0.2, 1.0};
      WbcOutput out;
      const WbcStatus status = wbc.Solve(in, out);
      ASSERT_TRUE(status == WbcStatus::kOk) << ToString(status);
      ExpectHigherLevelsExact(out);
      EXPECT_LE(out.tau.cwiseAbs().maxCoeff(), 80.0 + 1e-6);

      model::Vector18 applied;
      const model::Vector18 qacc = ForwardDynamics(scene, s, out, &applied);
      EXPECT_LT((qacc - out.u_dot).norm(), 1e-6 * (1.0 + out.u_dot.norm())) << seed;

      // inverse dynamics at the WBC's accelerations: actuation + contact forces
      Eigen::Map<model::Vector18>(scene.d()->qacc) = out.u_dot;
      mj_inverse(scene.m(), scene.d());
      model::Vector18 expected = applied;
      expected.tail<12>() += out.tau;
      const model::Vector18 inverse = Eigen::Map<const model::Vector18>(scene.d()->qfrc_inverse);
      EXPECT_LT((inverse - expected).norm(), 1e-7 * (1.0 + expected.norm())) << seed;
    }
  }
}

TEST_F(WbcTest, StandingStillCarriesTheWeightWithZeroAcceleration) {
  const WbcConfig config = LoadWbcConfig(std::string(STRIDE_SOURCE_DIR) + "/config/wbc/wbc.yaml");
  WholeBodyController wbc(model_, config);
  const State s = testing_util::StandingState(model_);
  WbcInput in = MakeInput(s, kStand);
  WbcOutput out;
  wbc.Solve(in, out);  // learns the CoM position to hold
  in.p_world_com_ref = wbc.dynamics().p_world_com;
  ASSERT_EQ(wbc.Solve(in, out), WbcStatus::kOk);
  Eigen::Vector3d total = Eigen::Vector3d::Zero();
  for (const auto& f : out.f_world_foot) total += f;
  const double weight = model_.total_mass() * -model_.mj()->opt.gravity[2];
  EXPECT_NEAR(total.z(), weight, 1e-6 * weight);
  EXPECT_LT(total.head<2>().norm(), 1e-6);
  EXPECT_LT(out.u_dot.norm(), 1e-8);
  // minimum-norm contact forces of the static problem: the model's gravity compensation
  model::RobotData data(model_);
  model::SetState(model_, data, s.base, s.q, s.qd);
  const model::Vector12 tau_static = model::GravityCompensationTorques(model_, data, {true, true, true, true});
  EXPECT_LT((out.tau - tau_static).cwiseAbs().maxCoeff(), 1e-4);
  EXPECT_GT(out.tau.cwiseAbs().maxCoeff(), 5.0);
}

TEST_F(WbcTest, FrictionPyramidsHoldForTiltedNormals) {
  WbcConfig config = ZeroGainConfig();
  for (const bool inscribed : {false, true}) {
    config.inscribed_pyramid = inscribed;
    WholeBodyController wbc(model_, config);
    State s = testing_util::PerturbedState(model_, 5, 0.2);
    WbcInput in = MakeInput(s, kStand);
    const double tilt = 20.0 * M_PI / 180.0;
    const std::array<Eigen::Vector3d, 4> axes = {Eigen::Vector3d::UnitX(), Eigen::Vector3d::UnitY(),
                                                 -Eigen::Vector3d::UnitX(), Eigen::Vector3d(1, 1, 0).normalized()};
    for (int leg = 0; leg < 4; ++leg) {
      in.n_world_terrain[leg] = Eigen::AngleAxisd(tilt, axes[leg]) * Eigen::Vector3d::UnitZ();
      in.friction_coefficient[leg] = 0.4;
    }
    in.a_world_com_ref = {6.0, 4.0, 0.0};  // beyond what friction allows
    WbcOutput out;
    wbc.Solve(in, out);
    ASSERT_NE(out.status, WbcStatus::kLevelFailed);
    ExpectHigherLevelsExact(out);
    const Eigen::Vector3d heading = wbc.dynamics().R_world_base.col(0);
    double max_ratio = 0.0;
    for (int leg = 0; leg < 4; ++leg) {
      const Eigen::Vector3d n = in.n_world_terrain[leg].normalized();
      const Eigen::Vector3d h = (heading - heading.dot(n) * n).normalized();
      const Eigen::Vector3d l = n.cross(h);
      const Eigen::Vector3d& f = out.f_world_foot[leg];
      const double fn = f.dot(n);
      const double mu = inscribed ? 0.4 / std::sqrt(2.0) : 0.4;
      EXPECT_GE(fn, config.min_normal_force - 1e-6) << leg;
      EXPECT_LE(std::abs(f.dot(h)), mu * fn + 1e-6) << leg;
      EXPECT_LE(std::abs(f.dot(l)), mu * fn + 1e-6) << leg;
      if (inscribed) {
        EXPECT_LE((f - fn * n).norm(), 0.4 * fn + 1e-6) << leg;  // eq 5.2
      }
      max_ratio = std::max(max_ratio, std::max(std::abs(f.dot(h)), std::abs(f.dot(l))) / (mu * fn));
    }
    EXPECT_GT(max_ratio, 0.999);                                    // the pyramid is binding: the check can fail
    EXPECT_GT(out.levels[kMotionTracking].equality_residual, 1.0);  // CoM task gave way
  }
}

TEST_F(WbcTest, FlatNormalsWouldViolateTheTiltedPyramid) {
  // the same request with the default flat normal yields forces outside the tilted cone
  WholeBodyController wbc(model_, ZeroGainConfig());
  State s = testing_util::PerturbedState(model_, 5, 0.2);
  WbcInput in = MakeInput(s, kStand);
  for (int leg = 0; leg < 4; ++leg) in.friction_coefficient[leg] = 0.4;
  in.a_world_com_ref = {6.0, 0.0, 0.0};
  WbcOutput out;
  wbc.Solve(in, out);
  const Eigen::Vector3d n = Eigen::AngleAxisd(20.0 * M_PI / 180.0, -Eigen::Vector3d::UnitY()) *
                            Eigen::Vector3d::UnitZ();  // slope facing -x: opposes +x pushing
  double worst = -1e9;
  for (int leg = 0; leg < 4; ++leg) {
    const Eigen::Vector3d& f = out.f_world_foot[leg];
    worst = std::max(worst, (f - f.dot(n) * n).norm() - 0.4 * f.dot(n));
  }
  EXPECT_GT(worst, 1.0);
}

TEST_F(WbcTest, LowerPriorityTaskNeverDegradesHigherOnes) {
  WholeBodyController wbc(model_, ZeroGainConfig());
  State s = testing_util::PerturbedState(model_, 2, 0.3);
  WbcInput in = MakeInput(s, kStand);
  for (double& mu : in.friction_coefficient) mu = 0.3;
  WbcOutput reachable, unreachable;
  wbc.Solve(in, reachable);
  in.a_world_com_ref = {15.0, 0.0, 0.0};  // needs mu > 1.5: conflicts with priority 2
  ASSERT_EQ(wbc.Solve(in, unreachable), WbcStatus::kOk);
  for (const WbcOutput* out : {&reachable, &unreachable}) ExpectHigherLevelsExact(*out);
  EXPECT_EQ(unreachable.levels[kTorqueAndForceLimits].max_slack, 0.0);
  EXPECT_GT(unreachable.levels[kMotionTracking].equality_residual, 5.0);
  EXPECT_LT(unreachable.a_world_com_des.x() - 0.0, 15.0 + 1e-12);

  // independent check of levels 4 (and that 5 did not degrade it): one QP
  //   min |A4 xi - b4|^2  s.t.  level-1 and level-3 rows as equalities, level-2 rows
  const HierarchicalQp& ho = wbc.hierarchy();
  const int n = kNumWbcVariables;
  Eigen::MatrixXd A_eq(6 + 12, n);
  Eigen::VectorXd b_eq(6 + 12);
  A_eq << ho.A(kEquationsOfMotion), ho.A(kContactMotion);
  b_eq << ho.b(kEquationsOfMotion), ho.b(kContactMotion);
  const Eigen::MatrixXd& D = ho.D(kTorqueAndForceLimits);
  const Eigen::VectorXd& f = ho.f(kTorqueAndForceLimits);
  const Eigen::MatrixXd& A4 = ho.A(kMotionTracking);
  const Eigen::VectorXd& b4 = ho.b(kMotionTracking);
  const Eigen::MatrixXd H = A4.transpose() * A4 + 1e-9 * Eigen::MatrixXd::Identity(n, n);
  qp::DenseQpSolver direct;
  direct.Configure(n, 18, static_cast<int>(D.rows()));
  Eigen::VectorXd xi(n);
  ASSERT_EQ(direct.Solve(H, -A4.transpose() * b4, A_eq, b_eq, -D, -f, xi), qp::QpStatus::kOptimal);
  const double direct_residual = (A4 * xi - b4).norm();
  EXPECT_NEAR(unreachable.levels[kMotionTracking].equality_residual, direct_residual, 1e-4 * direct_residual);
}

TEST_F(WbcTest, TorqueLimitsOutrankMotionTracking) {
  // 3 N m cannot hold the robot up: priority 2 (torque limits) holds exactly, the base
  // falls (the priority-4 task "no CoM acceleration" gives way) while priorities 1 and 3
  // (equations of motion, feet fixed) still hold
  WbcConfig config = ZeroGainConfig();
  config.torque_limit = 3.0;
  WholeBodyController wbc(model_, config);
  const State s = testing_util::StandingState(model_);
  WbcOutput out;
  ASSERT_EQ(wbc.Solve(MakeInput(s, kStand), out), WbcStatus::kOk);
  EXPECT_LE(out.tau.cwiseAbs().maxCoeff(), 3.0 + 1e-6);
  EXPECT_LT(out.levels[kTorqueAndForceLimits].max_violation, 1e-6);
  EXPECT_LT(out.levels[kEquationsOfMotion].equality_residual, 1e-6);
  EXPECT_LT(out.levels[kContactMotion].equality_residual, 1e-6);
  EXPECT_GT(out.levels[kMotionTracking].equality_residual, 1.0);
  EXPECT_LT(out.u_dot[2], -1.0);  // falling
}

TEST_F(WbcTest, SwingFootReachesCommandedAcceleration) {
  testing_util::Scene scene;
  for (int i = 0; i < scene.m()->nv; ++i) scene.m()->dof_frictionloss[i] = 0.0;
  WholeBodyController wbc(model_, ZeroGainConfig());
  State s = testing_util::PerturbedState(model_, 3, 0.3);
  s.base.p_world_base.z() += 0.3;
  // three stance legs: CoM, base and swing-foot tasks are jointly feasible
  constexpr std::array<bool, 4> kThreeLegs = {true, false, true, true};
  WbcInput in = MakeInput(s, kThreeLegs);
  in.a_world_foot_ref[1] = {1.0, 0.5, 3.0};  // RF
  in.a_world_com_ref = {0.2, -0.1, 0.3};
  WbcOutput out;
  ASSERT_EQ(wbc.Solve(in, out), WbcStatus::kOk);
  EXPECT_LT(out.levels[kMotionTracking].equality_residual, 1e-6);
  const model::Vector18 qacc = ForwardDynamics(scene, s, out);

  // foot accelerations along MuJoCo's motion: second difference of positions
  auto feet_at = [&](double t) {
    scene.SetState(s);
    model::Vector18 displacement =
        model::Vector18(Eigen::Map<const model::Vector18>(scene.d()->qvel)) * t + 0.5 * qacc * t * t;
    mj_integratePos(scene.m(), scene.d()->qpos, displacement.data(), 1.0);
    mj_kinematics(scene.m(), scene.d());
    std::array<Eigen::Vector3d, 4> p;
    for (int leg = 0; leg < 4; ++leg) {
      const int site = mj_name2id(scene.m(), mjOBJ_SITE, (std::string(hal::kLegNames[leg]) + "_foot").c_str());
      p[leg] = Eigen::Map<const Eigen::Vector3d>(scene.d()->site_xpos + 3 * site);
    }
    return p;
  };
  const double t = 1e-4;
  const auto plus = feet_at(t), zero = feet_at(0.0), minus = feet_at(-t);
  for (int leg = 0; leg < 4; ++leg) {
    const Eigen::Vector3d accel = (plus[leg] - 2.0 * zero[leg] + minus[leg]) / (t * t);
    const Eigen::Vector3d expected = kThreeLegs[leg] ? Eigen::Vector3d::Zero() : in.a_world_foot_ref[leg];
    EXPECT_LT((accel - expected).norm(), 5e-3) << leg << ": " << accel.transpose();
  }
}

TEST_F(WbcTest, ForceModulationUnloadsAFoot) {
  WholeBodyController wbc(model_, ZeroGainConfig());
  WbcInput in = MakeInput(testing_util::StandingState(model_), kStand);
  in.max_normal_force[0] = 20.0;  // LF about to lift off
  WbcOutput out;
  ASSERT_NE(wbc.Solve(in, out), WbcStatus::kLevelFailed);
  EXPECT_LE(out.f_world_foot[0].z(), 20.0 + 1e-6);
  EXPECT_GE(out.f_world_foot[0].z(), 10.0 - 1e-6);
  ExpectHigherLevelsExact(out);
  WbcOutput free_out;
  in.max_normal_force[0] = std::numeric_limits<double>::infinity();
  wbc.Solve(in, free_out);
  EXPECT_GT(free_out.f_world_foot[0].z(), 60.0);
}

TEST_F(WbcTest, InvalidInputIsReportedNotThrown) {
  WholeBodyController wbc(model_, ZeroGainConfig());
  WbcInput in = MakeInput(testing_util::StandingState(model_), kStand);
  in.qd[4] = std::nan("");
  WbcOutput out;
  EXPECT_EQ(wbc.Solve(in, out), WbcStatus::kInvalidInput);
  EXPECT_EQ(out.tau.norm(), 0.0);
}

TEST_F(WbcTest, SolveDoesNotAllocate) {
  if (!testing::kMallocCounterAvailable) GTEST_SKIP() << "malloc is owned by the sanitizer";
  WholeBodyController wbc(model_, ZeroGainConfig());
  std::vector<WbcInput> inputs;
  for (unsigned seed = 1; seed <= 4; ++seed) {
    WbcInput in = MakeInput(testing_util::PerturbedState(model_, seed, 0.5), seed % 2 ? kTrot : kStand);
    in.a_world_com_ref = {seed * 2.0, 0.0, 0.0};
    inputs.push_back(in);
  }
  WbcOutput out;
  wbc.Solve(inputs[0], out);
  std::size_t allocations = 0;
  int solved = 0;
  {
    testing::MallocCounter counter;
    for (int k = 0; k < 40; ++k) solved += wbc.Solve(inputs[k % inputs.size()], out) != WbcStatus::kLevelFailed;
    allocations = counter.count();
  }
  EXPECT_EQ(allocations, 0u);
  EXPECT_EQ(solved, 40);
}

}  // namespace
}  // namespace stride::wbc
