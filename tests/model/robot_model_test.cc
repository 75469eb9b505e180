// The controller's model functions against MuJoCo's own simulation of the same robot.
#include "model/robot_model.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <random>

#include "test_support/test_paths.h"

namespace stride::model {
namespace {

// a floor scene in the test's scratch folder that includes the robot model
std::string WriteFloorScene() {
  const std::string dir = testing::ScratchDir();
  const std::string include = std::filesystem::relative(testing::SourcePath("models/anymal/anymal.xml"), dir).string();
  const std::string path = dir + "/floor.xml";
  std::ofstream(path) << "<mujoco><include file=\"" << include << "\"/><worldbody>"
                      << "<geom name=\"floor\" type=\"plane\" size=\"5 5 0.1\" contype=\"0\" "
                      << "conaffinity=\"1\"/></worldbody></mujoco>";
  return path;
}

TEST(RobotModel, LoadsAndKnowsKeyframes) {
  const RobotModel model(testing::SourcePath("models/anymal/anymal.xml"));
  EXPECT_NEAR(model.total_mass(), 52.13, 0.01);
  EXPECT_NEAR(model.KeyframeBaseHeight("stand"), 0.559, 1e-9);
  EXPECT_NEAR(model.KeyframeJoints("stand")[1], 0.5236, 1e-9);
  EXPECT_THROW(model.KeyframeJoints("no_such_pose"), std::runtime_error);
  EXPECT_THROW(RobotModel("/nonexistent.xml"), std::runtime_error);
}

// hip, thigh / shank origins and CoM: the joint anchor from the body pose and the joint's
// local position, and the mass-weighted mean of the bodies' inertial frames
TEST(RobotModel, PositionsMatchTheBodyKinematics) {
  const RobotModel model(testing::SourcePath("models/anymal/anymal.xml"));
  RobotData data(model);
  BaseState base;
  base.p_world_base = {0.3, 0.1, 0.52};
  base.quat_world_base = Eigen::Vector4d(0.98, 0.05, -0.1, 0.15).normalized();
  Vector12 q = model.KeyframeJoints("stand");
  q[4] += 0.2;
  SetState(model, data, base, q, Vector12::Zero());
  const mjModel* m = model.mj();
  const mjData* d = data.mj();
  Eigen::Vector3d com = Eigen::Vector3d::Zero();
  for (int b = 1; b < m->nbody; ++b) com += m->body_mass[b] * Eigen::Map<const Eigen::Vector3d>(d->xipos + 3 * b);
  com /= model.total_mass();
  EXPECT_LT((CenterOfMass(model, data) - com).norm(), 1e-12);
  for (int leg = 0; leg < hal::kNumLegs; ++leg) {
    const int joint = model.hfe_joint(leg);
    const int body = m->jnt_bodyid[joint];
    const Eigen::Matrix3d R = Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(d->xmat + 9 * body);
    const Eigen::Vector3d anchor = Eigen::Map<const Eigen::Vector3d>(d->xpos + 3 * body) +
                                   R * Eigen::Map<const Eigen::Vector3d>(m->jnt_pos + 3 * joint);
    EXPECT_LT((HipPosition(model, data, leg) - anchor).norm(), 1e-12) << hal::kLegNames[leg];
    EXPECT_EQ(std::string(mj_id2name(m, mjOBJ_BODY, body)), std::string(hal::kLegNames[leg]) + "_thigh");
    // the thigh's origin is its HFE joint; the shank hangs below it
    EXPECT_LT((ThighOrigin(model, data, leg) - anchor).norm(), 1e-9) << hal::kLegNames[leg];
    const double thigh_length = (ShankOrigin(model, data, leg) - ThighOrigin(model, data, leg)).norm();
    EXPECT_GT(thigh_length, 0.2);
    EXPECT_LT(thigh_length, 0.4);
    // the HAA joint: the anchor of the leg's HAA joint, the origin of the hip body
    const int haa = mj_name2id(m, mjOBJ_JOINT, (std::string(hal::kLegNames[leg]) + "_HAA").c_str());
    ASSERT_GE(haa, 0);
    const Eigen::Vector3d haa_anchor = Eigen::Map<const Eigen::Vector3d>(d->xanchor + 3 * haa);
    EXPECT_LT((HaaPosition(model, data, leg) - haa_anchor).norm(), 1e-9) << hal::kLegNames[leg];
  }
}

// The reach centre makes the kinematic constraint (eq 4.22) a bound on the knee: over random
// base poses and joint angles, |foot - centre|^2 - |foot - HFE|^2 stays one constant per leg
// (the HFE-foot distance is the knee's alone), while the HAA joint centre gives no such
// constant (its distance to the foot also changes with the HFE angle).
TEST(RobotModel, ReachCentreDistanceDiffersFromTheHfeFootDistanceByAConstant) {
  const RobotModel model(testing::SourcePath("models/anymal/anymal.xml"));
  RobotData data(model);
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> angle(-0.7, 0.7), pos(-1.0, 1.0);
  std::array<double, hal::kNumLegs> k{}, haa_min{}, haa_max{};
  haa_min.fill(1e9);
  haa_max.fill(-1e9);
  for (int sample = 0; sample < 200; ++sample) {
    BaseState base;
    base.p_world_base = {pos(rng), pos(rng), 0.5 + 0.1 * pos(rng)};
    base.quat_world_base = Eigen::Vector4d(1.0, 0.2 * pos(rng), 0.2 * pos(rng), pos(rng)).normalized();
    Vector12 q = model.KeyframeJoints("stand");
    for (int j = 0; j < hal::kNumJoints; ++j) q[j] += angle(rng);
    SetState(model, data, base, q, Vector12::Zero());
    for (int leg = 0; leg < hal::kNumLegs; ++leg) {
      const Eigen::Vector3d foot = FootPosition(model, data, leg);
      const double hfe2 = (foot - HipPosition(model, data, leg)).squaredNorm();
      const double d = (foot - ReachCentre(model, data, leg)).squaredNorm() - hfe2;
      if (sample == 0) k[leg] = d;
      EXPECT_NEAR(d, k[leg], 1e-9) << hal::kLegNames[leg] << " sample " << sample;
      const double haa = (foot - HaaPosition(model, data, leg)).squaredNorm() - hfe2;
      haa_min[leg] = std::min(haa_min[leg], haa);
      haa_max[leg] = std::max(haa_max[leg], haa);
    }
  }
  for (int leg = 0; leg < hal::kNumLegs; ++leg) {
    // anymal_facts.md: HAA->HFE lateral 0.08381, foot 0.197 lateral of the HAA: k = a^2 + 2 a (0.197 - a)
    EXPECT_NEAR(k[leg], 0.08381 * 0.08381 + 2 * 0.08381 * (0.197 - 0.08381), 2e-3) << hal::kLegNames[leg];
    EXPECT_GT(haa_max[leg] - haa_min[leg], 0.05) << hal::kLegNames[leg];
  }
}

TEST(RobotModel, FootJacobianMatchesFiniteDifferences) {
  const RobotModel model(testing::SourcePath("models/anymal/anymal.xml"));
  RobotData data(model);
  BaseState base;
  base.p_world_base = {0.1, -0.2, 0.5};
  base.quat_world_base = Eigen::Vector4d(0.96, 0.1, -0.15, 0.2).normalized();
  Vector12 q = model.KeyframeJoints("stand");
  q += Vector12::LinSpaced(-0.2, 0.25);
  SetState(model, data, base, q, Vector12::Zero());
  for (int leg = 0; leg < 4; ++leg) {
    Matrix3x18 j;
    FootJacobian(model, data, leg, j);
    const double h = 1e-6;
    for (int k = 0; k < hal::kNumJoints; ++k) {
      Vector12 qp = q, qm = q;
      qp[k] += h;
      qm[k] -= h;
      SetState(model, data, base, qp, Vector12::Zero());
      const Eigen::Vector3d fp = FootPosition(model, data, leg);
      SetState(model, data, base, qm, Vector12::Zero());
      const Eigen::Vector3d fm = FootPosition(model, data, leg);
      EXPECT_LT(((fp - fm) / (2 * h) - j.col(6 + k)).norm(), 1e-6) << "leg " << leg << " joint " << k;
    }
    SetState(model, data, base, q, Vector12::Zero());
  }
}

// Independent truth: MuJoCo simulating the robot on a floor with exactly the
// gravity-compensation torques (no feedback) must keep it nearly still.
TEST(RobotModel, GravityCompensationHoldsTheRobotInMujocoSimulation) {
  const RobotModel model(testing::SourcePath("models/anymal/anymal.xml"));
  RobotData data(model);
  const std::string scene_path = WriteFloorScene();
  char error[1000] = "";
  mjModel* m = mj_loadXML(scene_path.c_str(), nullptr, error, sizeof(error));
  ASSERT_NE(m, nullptr) << error;
  mjData* d = mj_makeData(m);
  mj_resetDataKeyframe(m, d, mj_name2id(m, mjOBJ_KEY, "stand"));
  d->qpos[2] += 0.002;  // settle from 2 mm above
  const double z0 = 0.559;
  double max_joint_drift = 0.0;
  for (int step = 0; step < 800; ++step) {  // 0.4 s
    BaseState base;
    base.p_world_base = Eigen::Map<Eigen::Vector3d>(d->qpos);
    base.quat_world_base = Eigen::Map<Eigen::Vector4d>(d->qpos + 3);
    SetState(model, data, base, Eigen::Map<Vector12>(d->qpos + 7), Vector12::Zero());
    const Vector12 tau = GravityCompensationTorques(model, data, {true, true, true, true});
    for (int j = 0; j < 12; ++j) d->ctrl[j] = tau[j];
    mj_step(m, d);
    for (int j = 0; j < 12; ++j) {
      max_joint_drift = std::max(max_joint_drift, std::abs(d->qpos[7 + j] - m->key_qpos[7 + j]));
    }
  }
  EXPECT_NEAR(d->qpos[2], z0, 0.01);  // soft contact sinks a few mm, no collapse
  EXPECT_LT(max_joint_drift, 0.05);   // rad
  // without the feed-forward the robot collapses: the check can fail
  mj_resetDataKeyframe(m, d, mj_name2id(m, mjOBJ_KEY, "stand"));
  for (int step = 0; step < 800; ++step) {
    mju_zero(d->ctrl, 12);
    mj_step(m, d);
  }
  EXPECT_LT(d->qpos[2], z0 - 0.05);
  mj_deleteData(d);
  mj_deleteModel(m);
}

}  // namespace
}  // namespace stride::model
