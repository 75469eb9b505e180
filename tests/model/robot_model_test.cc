// The controller's model functions against MuJoCo's own simulation of the same robot.
#include "model/robot_model.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "test_support/test_paths.h"

namespace stride::model {
namespace {

// a floor scene in the test's scratch folder that includes the robot model
std::string WriteFloorScene() {
  const std::string dir = testing::ScratchDir();
  const std::string include =
      std::filesystem::relative(testing::SourcePath("models/anymal/anymal.xml"), dir).string();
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
  EXPECT_NEAR(d->qpos[2], z0, 0.01);     // soft contact sinks a few mm, no collapse
  EXPECT_LT(max_joint_drift, 0.05);      // rad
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
