// The shipped terrain scenarios (issue 11, item 8) are right before anything runs: each
// loads and passes the runner's pre-flight, has the stereo camera and the traversal
// criteria, starts on level terrain (on the platform for the down scenes), and its walk
// command carries the robot past the goal, which lies on the terrain beyond the feature.
// Terrain heights come from the generated scene by MuJoCo's ray casting.
#include <gtest/gtest.h>
#include <mujoco/mujoco.h>

#include <cmath>
#include <string>

#include "scenarios/parser/scenario.h"
#include "terrain_scenes/scene_generator.h"
#include "test_support/test_paths.h"
#include "tools/runner/preflight.h"

namespace stride {
namespace {

struct Expected {
  const char* name;
  double start_height;  // m, terrain under the robot at the start
  double goal_height;   // m, terrain at the goal on the walking line
};

double TerrainHeight(const mjModel* m, mjData* d, double x, double y) {
  const mjtNum from[3] = {x, y, 5.0}, down[3] = {0, 0, -1};
  const mjtByte terrain_only[mjNGROUP] = {1, 0, 0, 0, 0, 0};
  int geom = -1;
  const double dist = mj_ray(m, d, from, down, terrain_only, 1, -1, &geom);
  return dist < 0 ? NAN : 5.0 - dist;
}

class TerrainScenarioFile : public ::testing::TestWithParam<Expected> {};

TEST_P(TerrainScenarioFile, IsReadyToRun) {
  const Expected& e = GetParam();
  const auto sc = scenario::LoadScenario(testing::SourcePath(std::string("scenarios/") + e.name + ".yaml"));
  EXPECT_NO_THROW(runner::PreflightScenario(sc, STRIDE_SOURCE_DIR));
  ASSERT_TRUE(sc.depth_camera.has_value());
  EXPECT_EQ(sc.depth_camera->model, hal::DepthModel::kStereoNoise);
  const auto& cr = sc.criteria;
  ASSERT_TRUE(cr.reach.has_value());
  ASSERT_TRUE(cr.reach->x_min.has_value());
  EXPECT_EQ(cr.max_tilt_deg, 15.0);
  EXPECT_EQ(cr.max_stance_slip_m, 0.02);
  ASSERT_TRUE(cr.hip_foot_distance_m.has_value());
  EXPECT_EQ((*cr.hip_foot_distance_m)[0], 0.30);
  EXPECT_EQ((*cr.hip_foot_distance_m)[1], 0.62);
  EXPECT_TRUE(cr.no_body_contact);
  EXPECT_TRUE(cr.no_safety_trips);
  EXPECT_GE(cr.min_base_height, 0.3);

  // stand, walk, stand; the goal must be reached while the walk command lasts
  ASSERT_EQ(sc.commands.size(), 3u);
  const auto& walk = sc.commands[1];
  ASSERT_EQ(walk.behavior, command::Behavior::kWalk);
  EXPECT_EQ(cr.reach->by_s, sc.commands[2].t);
  EXPECT_LE(sc.commands[2].t + 3.0, sc.duration_s) << "time to stand still at the end";
  // world velocity of the heading-frame command, the walk less 1 s of ramp
  const double yaw = sc.initial.yaw_deg * M_PI / 180.0;
  const double vx_world = std::cos(yaw) * walk.velocity[0] - std::sin(yaw) * walk.velocity[1];
  const double walked_x = sc.initial.position[0] + vx_world * (sc.commands[2].t - walk.t - 1.0);
  EXPECT_GE(walked_x, *cr.reach->x_min + 0.9) << "the walk takes the base about 1 m past the goal";

  const std::string dir = testing::ScratchDir();
  const std::string scene = scenes::WriteScene(sc.scene, dir, testing::SourcePath("models/anymal/anymal.xml"));
  char error[1000] = "";
  mjModel* m = mj_loadXML(scene.c_str(), nullptr, error, sizeof(error));
  ASSERT_NE(m, nullptr) << error;
  mjData* d = mj_makeData(m);
  mj_forward(m, d);
  // level under the whole stance (feet within 0.45 m along and 0.3 m across the heading)
  const double c = std::cos(yaw), s = std::sin(yaw);
  for (double along : {-0.5, 0.0, 0.5}) {
    for (double across : {-0.35, 0.35}) {
      const double x = sc.initial.position[0] + c * along - s * across;
      const double y = sc.initial.position[1] + s * along + c * across;
      EXPECT_NEAR(TerrainHeight(m, d, x, y), e.start_height, 1e-6) << along << " " << across;
    }
  }
  // the goal and the end of the walk lie on the terrain beyond the feature
  EXPECT_NEAR(TerrainHeight(m, d, *cr.reach->x_min, 0.0), e.goal_height, 1e-6);
  EXPECT_NEAR(TerrainHeight(m, d, walked_x + 0.5, 0.0), e.goal_height, 1e-6) << "the walk stays on the terrain";
  mj_deleteData(d);
  mj_deleteModel(m);
}

INSTANTIATE_TEST_SUITE_P(
    Shipped, TerrainScenarioFile,
    ::testing::Values(Expected{"trot_step_up", 0.0, 0.15}, Expected{"static_walk_step_up", 0.0, 0.15},
                      Expected{"trot_step_down", 0.15, 0.0}, Expected{"static_walk_step_down", 0.15, 0.0},
                      Expected{"lateral_walk_step", 0.0, 0.10}, Expected{"trot_slanted_step", 0.0, 0.15},
                      Expected{"trot_rubble", 0.0, 0.0}, Expected{"static_walk_rubble", 0.0, 0.0},
                      Expected{"static_walk_stairs_up", 0.0, 0.60}, Expected{"static_walk_stairs_down", 0.60, 0.0},
                      Expected{"static_walk_step_up_drift", 0.0, 0.15},
                      Expected{"static_walk_step_up_drift_uncorrected", 0.0, 0.15}),
    [](const ::testing::TestParamInfo<Expected>& info) { return std::string(info.param.name); });

}  // namespace
}  // namespace stride
