// Sanity of models/anymal/anymal.xml against shared/anymal_facts.md.
#include <gtest/gtest.h>
#include <mujoco/mujoco.h>

#include <cmath>
#include <string>

#include "hal/robot_types.h"
#include "test_support/test_paths.h"

namespace {

class AnymalModel : public ::testing::Test {
 protected:
  void SetUp() override {
    char error[1000] = "";
    model_ = mj_loadXML(stride::testing::SourcePath("models/anymal/anymal.xml").c_str(), nullptr, error, sizeof(error));
    ASSERT_NE(model_, nullptr) << error;
    data_ = mj_makeData(model_);
  }
  void TearDown() override {
    mj_deleteData(data_);
    mj_deleteModel(model_);
  }
  mjModel* model_ = nullptr;
  mjData* data_ = nullptr;
};

TEST_F(AnymalModel, TotalMassMatchesFacts) {
  double mass = 0;
  for (int b = 0; b < model_->nbody; ++b) mass += model_->body_mass[b];
  EXPECT_NEAR(mass, 52.13, 0.01);
  EXPECT_NEAR(model_->body_mass[mj_name2id(model_, mjOBJ_BODY, "base")], 26.373, 1e-9);
}

TEST_F(AnymalModel, JointsInHalOrderWithFactAxes) {
  ASSERT_EQ(model_->nq, 19);
  ASSERT_EQ(model_->nv, 18);
  for (int j = 0; j < stride::hal::kNumJoints; ++j) {
    const int id = mj_name2id(model_, mjOBJ_JOINT, stride::hal::kJointNames[j]);
    ASSERT_GE(id, 0) << stride::hal::kJointNames[j];
    EXPECT_EQ(model_->jnt_qposadr[id], 7 + j);
    const double* axis = model_->jnt_axis + 3 * id;
    const bool haa = (j % 3 == 0);
    EXPECT_DOUBLE_EQ(axis[0], haa ? 1.0 : 0.0);
    EXPECT_DOUBLE_EQ(axis[1], haa ? 0.0 : 1.0);
    EXPECT_EQ(model_->jnt_limited[id], haa ? 1 : 0);
  }
  const int lf = mj_name2id(model_, mjOBJ_JOINT, "LF_HAA");
  const int rf = mj_name2id(model_, mjOBJ_JOINT, "RF_HAA");
  EXPECT_DOUBLE_EQ(model_->jnt_range[2 * lf], -0.72);
  EXPECT_DOUBLE_EQ(model_->jnt_range[2 * lf + 1], 0.49);
  EXPECT_DOUBLE_EQ(model_->jnt_range[2 * rf], -0.49);
  EXPECT_DOUBLE_EQ(model_->jnt_range[2 * rf + 1], 0.72);
  for (int a = 0; a < model_->nu; ++a) {
    EXPECT_DOUBLE_EQ(model_->actuator_ctrlrange[2 * a + 1], 80.0);
  }
}

TEST_F(AnymalModel, FootPositionsAtZeroMatchFacts) {
  mj_resetData(model_, data_);
  data_->qpos[2] = 0.0;
  mj_kinematics(model_, data_);
  for (int l = 0; l < 4; ++l) {
    const std::string name = std::string(stride::hal::kLegNames[l]) + "_foot";
    const double* p = data_->site_xpos + 3 * mj_name2id(model_, mjOBJ_SITE, name.c_str());
    const double sx = (l < 2) ? 1 : -1, sy = (l % 2 == 0) ? 1 : -1;
    EXPECT_NEAR(p[0], sx * 0.44775, 1e-5) << name;
    EXPECT_NEAR(p[1], sy * 0.30116, 1e-5) << name;
    EXPECT_NEAR(p[2], -0.60047, 1e-5) << name;
  }
}

TEST_F(AnymalModel, StandKeyframeFeetTouchGroundAtNominalHeight) {
  const int key = mj_name2id(model_, mjOBJ_KEY, "stand");
  ASSERT_GE(key, 0);
  mj_resetDataKeyframe(model_, data_, key);
  EXPECT_NEAR(data_->qpos[2], 0.559, 1e-9);
  mj_kinematics(model_, data_);
  for (int l = 0; l < 4; ++l) {
    const std::string name = std::string(stride::hal::kLegNames[l]) + "_foot";
    const int geom = mj_name2id(model_, mjOBJ_GEOM, name.c_str());
    const double bottom = data_->geom_xpos[3 * geom + 2] - model_->geom_size[3 * geom];
    EXPECT_NEAR(bottom, 0.0, 1e-3) << name;  // sphere bottom on z = 0
  }
}

TEST_F(AnymalModel, FrontCameraPoseFromFacts) {
  const int cam = mj_name2id(model_, mjOBJ_CAMERA, "depth_front");
  ASSERT_GE(cam, 0);
  EXPECT_NEAR(model_->cam_pos[3 * cam], 0.48373, 1e-9);
  EXPECT_NEAR(model_->cam_fovy[cam], 58.0, 1e-9);
  mj_resetData(model_, data_);
  mj_forward(model_, data_);
  // optical axis (-z of the camera frame) points forward and 30 deg down
  const double* r = data_->cam_xmat + 9 * cam;
  const double axis[3] = {-r[2], -r[5], -r[8]};
  EXPECT_NEAR(axis[0], std::cos(M_PI / 6), 1e-5);
  EXPECT_NEAR(axis[2], -0.5, 1e-5);
}

}  // namespace
