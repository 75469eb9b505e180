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
  for (TerrainType type : {TerrainType::kFlat, TerrainType::kStep, TerrainType::kSlantedStep, TerrainType::kRubble,
                           TerrainType::kStairs}) {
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
  EXPECT_NEAR(TerrainHeight(scene.m, scene.d, 3.8, 0.0), 0.0, 1e-9);  // beyond its length
  EXPECT_NEAR(TerrainHeight(scene.m, scene.d, 2.0, 1.1), 0.0, 1e-9);  // beside its width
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

TEST(SceneGenerator, StepDownIsAPlatformEndingAtTheEdge) {
  SceneParams p = Params(TerrainType::kStep);
  p.step = {0.15, 1.2, 2.0, 2.5, Direction::kDown};
  const std::string xml = GenerateSceneXml(p, "r.xml");
  EXPECT_EQ(xml.find("quat="), std::string::npos) << "a plain box, not one turned by pi";
  const Loaded scene(WriteScene(p, testing::ScratchDir(), Robot()));
  ASSERT_NE(scene.m, nullptr);
  // platform from 1.2 - 2.5 = -1.3 to the edge at 1.2, the ground beyond
  EXPECT_NEAR(TerrainHeight(scene.m, scene.d, 0.0, 0.0), 0.15, 1e-9);
  EXPECT_NEAR(TerrainHeight(scene.m, scene.d, -1.25, 0.9), 0.15, 1e-9);
  EXPECT_NEAR(TerrainHeight(scene.m, scene.d, 1.19, 0.0), 0.15, 1e-9);
  EXPECT_NEAR(TerrainHeight(scene.m, scene.d, 1.21, 0.0), 0.0, 1e-9);
  EXPECT_NEAR(TerrainHeight(scene.m, scene.d, 3.0, 0.0), 0.0, 1e-9);
  EXPECT_NEAR(TerrainHeight(scene.m, scene.d, -1.35, 0.0), 0.0, 1e-9);  // behind its length
  EXPECT_NEAR(TerrainHeight(scene.m, scene.d, 0.0, 1.1), 0.0, 1e-9);    // beside its width
}

TEST(SceneGenerator, UpStepFileIsUnchangedByTheDirectionKey) {
  // the default direction is up and writes what the scenes were before it existed
  SceneParams p = Params(TerrainType::kStep);
  p.step = {0.15, 1.45, 3.0, 2.0};
  const std::string xml = GenerateSceneXml(p, "r.xml");
  EXPECT_NE(xml.find("<geom name=\"step\" class=\"terrain\" type=\"box\" pos=\"2.450000 0.000000 0.075000\" "
                     "size=\"1.000000 1.500000 0.075000\"/>"),
            std::string::npos)
      << xml;
}

TEST(SceneGenerator, SlantedStepDownLiesOnTheOriginsSideOfTheEdge) {
  SceneParams p = Params(TerrainType::kSlantedStep);
  p.slanted_step.step = {0.15, 1.5, 3.0, 3.0, Direction::kDown};
  p.slanted_step.angle_deg = 30.0;
  const Loaded scene(WriteScene(p, testing::ScratchDir(), Robot()));
  ASSERT_NE(scene.m, nullptr);
  const double yaw = M_PI / 6;
  const double nx = std::cos(yaw), ny = std::sin(yaw);  // edge normal, pointing away from the origin
  const double ex = 1.5 * nx, ey = 1.5 * ny, tx = -ny, ty = nx;
  for (double s : {-1.2, 0.0, 1.2}) {
    const double x = ex + s * tx, y = ey + s * ty;
    EXPECT_NEAR(TerrainHeight(scene.m, scene.d, x - 0.02 * nx, y - 0.02 * ny), 0.15, 1e-6) << s;
    EXPECT_NEAR(TerrainHeight(scene.m, scene.d, x + 0.02 * nx, y + 0.02 * ny), 0.0, 1e-6) << s;
  }
  EXPECT_NEAR(TerrainHeight(scene.m, scene.d, 0.0, 0.0), 0.15, 1e-6);  // the robot starts on it
  // the edge crosses the walking line at distance / cos(angle)
  EXPECT_NEAR(TerrainHeight(scene.m, scene.d, 1.5 / nx - 0.01, 0.0), 0.15, 1e-6);
  EXPECT_NEAR(TerrainHeight(scene.m, scene.d, 1.5 / nx + 0.01, 0.0), 0.0, 1e-6);
}

TEST(SceneGenerator, SlantedStepDownWithInclineRisesTowardsTheOrigin) {
  SceneParams p = Params(TerrainType::kSlantedStep);
  p.slanted_step.step = {0.1, 1.5, 3.0, 2.0, Direction::kDown};
  p.slanted_step.angle_deg = 20.0;
  p.slanted_step.incline_deg = 5.0;
  const Loaded scene(WriteScene(p, testing::ScratchDir(), Robot()));
  ASSERT_NE(scene.m, nullptr);
  const double yaw = 20.0 * M_PI / 180.0;
  const double nx = std::cos(yaw), ny = std::sin(yaw);
  const double d = 0.5;  // back from the edge, towards the origin
  EXPECT_NEAR(TerrainHeight(scene.m, scene.d, (1.5 - d) * nx, (1.5 - d) * ny), 0.1 + d * std::tan(5.0 * M_PI / 180.0),
              2e-3);
  EXPECT_NEAR(TerrainHeight(scene.m, scene.d, (1.5 + 0.05) * nx, (1.5 + 0.05) * ny), 0.0, 1e-6);
}

TEST(SceneGenerator, StairsDownDescendByStepFromTheLanding) {
  SceneParams p = Params(TerrainType::kStairs);
  p.stairs = {3, 0.1, 0.3, 2.0, 1.0, 2.5, Direction::kDown};
  const Loaded scene(WriteScene(p, testing::ScratchDir(), Robot()));
  ASSERT_NE(scene.m, nullptr);
  // landing at 0.3 from -1.5 to 1.0; treads 0.2 on [1.0, 1.3], 0.1 on [1.3, 1.6]; then ground
  EXPECT_NEAR(TerrainHeight(scene.m, scene.d, -1.45, 0), 0.3, 1e-9);
  EXPECT_NEAR(TerrainHeight(scene.m, scene.d, 0.0, 0.9), 0.3, 1e-9);
  EXPECT_NEAR(TerrainHeight(scene.m, scene.d, 0.99, 0), 0.3, 1e-9);
  EXPECT_NEAR(TerrainHeight(scene.m, scene.d, 1.01, 0), 0.2, 1e-9);
  EXPECT_NEAR(TerrainHeight(scene.m, scene.d, 1.29, 0), 0.2, 1e-9);
  EXPECT_NEAR(TerrainHeight(scene.m, scene.d, 1.31, 0), 0.1, 1e-9);
  EXPECT_NEAR(TerrainHeight(scene.m, scene.d, 1.59, 0), 0.1, 1e-9);
  EXPECT_NEAR(TerrainHeight(scene.m, scene.d, 1.61, 0), 0.0, 1e-9);
  EXPECT_NEAR(TerrainHeight(scene.m, scene.d, -1.55, 0), 0.0, 1e-9);
  // a single step down is the landing alone
  p.stairs.count = 1;
  const Loaded single(WriteScene(p, testing::ScratchDir(), Robot()));
  ASSERT_NE(single.m, nullptr);
  EXPECT_NEAR(TerrainHeight(single.m, single.d, 0.9, 0), 0.1, 1e-9);
  EXPECT_NEAR(TerrainHeight(single.m, single.d, 1.1, 0), 0.0, 1e-9);
}

TEST(SceneParams, TerrainKindNamesTypeAndDirection) {
  SceneParams p;
  EXPECT_EQ(TerrainKind(p), "flat");
  p.type = TerrainType::kStep;
  EXPECT_EQ(TerrainKind(p), "step_up");
  p.step.direction = Direction::kDown;
  EXPECT_EQ(TerrainKind(p), "step_down");
  p.type = TerrainType::kSlantedStep;
  EXPECT_EQ(TerrainKind(p), "slanted_step_up");
  p.type = TerrainType::kStairs;
  p.stairs.direction = Direction::kDown;
  EXPECT_EQ(TerrainKind(p), "stairs_down");
  p.type = TerrainType::kRubble;
  EXPECT_EQ(TerrainKind(p), "rubble");
}

TEST(SceneParams, DirectionIsReadStrictly) {
  auto read = [](const std::string& text) {
    return ReadSceneParams(config::StrictMap(config::LoadYamlString(text, "s.yaml"), "s.yaml", "scene"), 1);
  };
  EXPECT_EQ(read("type: step\nstep: {height: 0.1, distance: 1, width: 2}\n").step.direction, Direction::kUp);
  EXPECT_EQ(read("type: step\nstep: {height: 0.1, distance: 1, width: 2, direction: down}\n").step.direction,
            Direction::kDown);
  EXPECT_EQ(read("type: slanted_step\nslanted_step: {height: 0.1, distance: 1, width: 2, angle_deg: 10, "
                 "direction: down}\n")
                .slanted_step.step.direction,
            Direction::kDown);
  EXPECT_EQ(read("type: stairs\nstairs: {count: 3, rise: 0.1, run: 0.3, width: 2, distance: 1, direction: down}\n")
                .stairs.direction,
            Direction::kDown);
  try {
    read("type: stairs\nstairs: {count: 3, rise: 0.1, run: 0.3, width: 2, distance: 1,\n  direction: downwards}\n");
    FAIL() << "expected an error";
  } catch (const config::ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("s.yaml:3:"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("'scene.stairs.direction' must be up or down, not 'downwards'"),
              std::string::npos)
        << e.what();
  }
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
  const auto node =
      config::LoadYamlString("type: step\nstep: {height: 0.1, distance: 1, width: 2, hieght: 3}\n", "s.yaml");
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
