// Scenes: determinism, every type loads in MuJoCo, and the geometry is where the
// parameters say (checked with MuJoCo's own ray casting).
#include "terrain_scenes/scene_generator.h"

#include <gtest/gtest.h>
#include <mujoco/mujoco.h>

#include <cmath>
#include <fstream>
#include <sstream>

#include "test_support/test_paths.h"

namespace stride::scenes {
namespace {

std::string Robot() { return testing::SourcePath("models/anymal/anymal.xml"); }

// height of the terrain at (x, y) by a ray from above (terrain = geom group 0)
double TerrainHeight(const mjModel* m, mjData* d, double x, double y) {
  const mjtNum from[3] = {x, y, 5.0}, down[3] = {0, 0, -1};
  const mjtByte terrain_only[mjNGROUP] = {1, 0, 0, 0, 0, 0};
  int geom = -1;
  const double dist = mj_ray(m, d, from, down, terrain_only, 1, -1, &geom);
  return dist < 0 ? NAN : 5.0 - dist;
}

struct Loaded {
  mjModel* m = nullptr;
  mjData* d = nullptr;
  explicit Loaded(const std::string& path) {
    char error[1000] = "";
    m = mj_loadXML(path.c_str(), nullptr, error, sizeof(error));
    EXPECT_NE(m, nullptr) << error;
    if (m) {
      d = mj_makeData(m);
      mj_forward(m, d);
    }
  }
  ~Loaded() {
    if (d) mj_deleteData(d);
    if (m) mj_deleteModel(m);
  }
};

SceneParams Params(TerrainType type, std::uint32_t seed = 3) {
  SceneParams p;
  p.type = type;
  p.seed = seed;
  return p;
}

TEST(SceneGenerator, SameParametersGiveIdenticalFiles) {
  for (TerrainType type : {TerrainType::kFlat, TerrainType::kStep, TerrainType::kSlantedStep,
                           TerrainType::kRubble, TerrainType::kStairs}) {
    const std::string dir = testing::ScratchDir();
    WriteScene(Params(type), dir + "/a", Robot());
    WriteScene(Params(type), dir + "/b", Robot());
    EXPECT_EQ(testing::ReadFile(dir + "/a/scene.xml"), testing::ReadFile(dir + "/b/scene.xml")) << ToString(type);
    EXPECT_EQ(testing::ReadFile(dir + "/a/terrain_texture.png"), testing::ReadFile(dir + "/b/terrain_texture.png"));
  }
}

TEST(SceneGenerator, SeedChangesRubble) {
  EXPECT_NE(GenerateSceneXml(Params(TerrainType::kRubble, 1), "r.xml"),
            GenerateSceneXml(Params(TerrainType::kRubble, 2), "r.xml"));
}

TEST(SceneGenerator, StepGeometryMatchesParameters) {
  SceneParams p = Params(TerrainType::kStep);
  p.step = {0.15, 1.2, 2.0, 2.5};
  const std::string dir = testing::ScratchDir();
  const Loaded scene(WriteScene(p, dir, Robot()));
  ASSERT_NE(scene.m, nullptr);
  EXPECT_NEAR(TerrainHeight(scene.m, scene.d, 1.19, 0.0), 0.0, 1e-9);
  EXPECT_NEAR(TerrainHeight(scene.m, scene.d, 1.21, 0.0), 0.15, 1e-9);
  EXPECT_NEAR(TerrainHeight(scene.m, scene.d, 3.6, 0.9), 0.15, 1e-9);
  EXPECT_NEAR(TerrainHeight(scene.m, scene.d, 3.8, 0.0), 0.0, 1e-9);   // beyond its length
  EXPECT_NEAR(TerrainHeight(scene.m, scene.d, 2.0, 1.1), 0.0, 1e-9);   // beside its width
}

TEST(SceneGenerator, SlantedStepEdgeIsRotatedAndTopInclined) {
  SceneParams p = Params(TerrainType::kSlantedStep);
  p.slanted_step.step = {0.1, 1.5, 3.0, 2.0};
  p.slanted_step.angle_deg = 30.0;
  p.slanted_step.incline_deg = 10.0;
  const Loaded scene(WriteScene(p, testing::ScratchDir(), Robot()));
  ASSERT_NE(scene.m, nullptr);
  const double yaw = M_PI / 6;
  // the edge line passes through distance * (cos, sin) perpendicular to that direction
  const double ex = 1.5 * std::cos(yaw), ey = 1.5 * std::sin(yaw);
  const double tx = -std::sin(yaw), ty = std::cos(yaw);  // along the edge
  for (double s : {-0.8, 0.0, 0.8}) {
    const double x = ex + s * tx, y = ey + s * ty;
    EXPECT_NEAR(TerrainHeight(scene.m, scene.d, x - 0.02 * std::cos(yaw), y - 0.02 * std::sin(yaw)), 0.0, 1e-6);
    const double d = 0.5;  // into the block: the top rises with the incline
    EXPECT_NEAR(TerrainHeight(scene.m, scene.d, x + d * std::cos(yaw), y + d * std::sin(yaw)),
                0.1 + d * std::tan(10.0 * M_PI / 180.0), 2e-3);
  }
}

TEST(SceneGenerator, StairsRiseByStep) {
  SceneParams p = Params(TerrainType::kStairs);
  p.stairs = {3, 0.1, 0.3, 2.0, 1.0, 1.5};
  const Loaded scene(WriteScene(p, testing::ScratchDir(), Robot()));
  ASSERT_NE(scene.m, nullptr);
  EXPECT_NEAR(TerrainHeight(scene.m, scene.d, 0.9, 0), 0.0, 1e-9);
  EXPECT_NEAR(TerrainHeight(scene.m, scene.d, 1.15, 0), 0.1, 1e-9);
  EXPECT_NEAR(TerrainHeight(scene.m, scene.d, 1.45, 0), 0.2, 1e-9);
  EXPECT_NEAR(TerrainHeight(scene.m, scene.d, 2.0, 0), 0.3, 1e-9);
}

TEST(SceneGenerator, RubbleBoxesInsideRegionAndHeightRange) {
  SceneParams p = Params(TerrainType::kRubble, 11);
  p.rubble = {30, 1.0, 2.0, -0.5, 0.5, 0.1, 0.2, 0.03, 0.06};
  const Loaded scene(WriteScene(p, testing::ScratchDir(), Robot()));
  ASSERT_NE(scene.m, nullptr);
  int boxes = 0;
  for (int g = 0; g < scene.m->ngeom; ++g) {
    const char* name = mj_id2name(scene.m, mjOBJ_GEOM, g);
    if (!name || std::string(name).rfind("rubble_", 0) != 0) continue;
    ++boxes;
    const double* pos = scene.m->geom_pos + 3 * g;
    EXPECT_GE(pos[0], 1.0);
    EXPECT_LE(pos[0], 2.0);
    const double top = pos[2] + scene.m->geom_size[3 * g + 2];
    EXPECT_GE(top, 0.03 - 1e-9);
    EXPECT_LE(top, 0.06 + 1e-9);
  }
  EXPECT_EQ(boxes, 30);
}

TEST(SceneParams, StrictYamlRejectsUnknownSceneKeys) {
  const auto node = config::LoadYamlString("type: step\nstep: {height: 0.1, distance: 1, width: 2, hieght: 3}\n", "s.yaml");
  try {
    ReadSceneParams(config::StrictMap(node, "s.yaml", "scene"), 1);
    FAIL() << "expected an error";
  } catch (const config::ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("hieght"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("s.yaml:2"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace stride::scenes
