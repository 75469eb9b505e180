// The video look of the scenes: it never touches the physics (the robot falling onto
// every kind of terrain moves bit for bit as in the scene without the look), its geoms
// collide with nothing and sit in the look's group, every terrain box has a twin of the
// same geometry, and the edge strips lie on the edges the parameters say (MuJoCo's own
// ray casting on the look's group).
#include "terrain_scenes/terrain_look.h"

#include <gtest/gtest.h>
#include <mujoco/mujoco.h>

#include <cmath>
#include <cstring>
#include <set>
#include <string>

#include "terrain_scenes/scene_generator.h"
#include "test_support/test_paths.h"

namespace stride::scenes {
namespace {

std::string Robot() { return testing::SourcePath("models/anymal/anymal.xml"); }

struct Loaded {
  mjModel* m = nullptr;
  mjData* d = nullptr;
  explicit Loaded(const std::string& path) {
    char error[1000] = "";
    m = mj_loadXML(path.c_str(), nullptr, error, sizeof(error));
    EXPECT_NE(m, nullptr) << error;
    if (m) d = mj_makeData(m);
  }
  ~Loaded() {
    if (d) mj_deleteData(d);
    if (m) mj_deleteModel(m);
  }
  Loaded(const Loaded&) = delete;
  Loaded& operator=(const Loaded&) = delete;
};

SceneParams Step(Direction direction = Direction::kUp) {
  SceneParams p;
  p.type = TerrainType::kStep;
  p.step = {0.15, 1.5, 4.0, 3.0, direction};
  return p;
}

SceneParams Stairs(Direction direction) {
  SceneParams p;
  p.type = TerrainType::kStairs;
  p.stairs = {4, 0.15, 0.30, 3.0, 1.5, 2.0, direction};
  return p;
}

SceneParams SlantedInclined() {
  SceneParams p;
  p.type = TerrainType::kSlantedStep;
  p.slanted_step.step = {0.12, 1.5, 3.0, 2.0};
  p.slanted_step.angle_deg = 25.0;
  p.slanted_step.incline_deg = 8.0;
  return p;
}

SceneParams Rubble() {
  SceneParams p;
  p.type = TerrainType::kRubble;
  p.seed = 5;
  p.rubble = {30, 1.0, 2.2, -0.6, 0.6, 0.1, 0.3, 0.03, 0.08};
  return p;
}

std::vector<SceneParams> EveryKind() {
  SceneParams flat;
  return {flat,
          Step(),
          Step(Direction::kDown),
          SlantedInclined(),
          Rubble(),
          Stairs(Direction::kUp),
          Stairs(Direction::kDown)};
}

std::string Name(const mjModel* m, int g) {
  const char* name = mj_id2name(m, mjOBJ_GEOM, g);
  return name ? name : "";
}

// the first hit of a ray on the look's geoms only: distance and material name
struct Hit {
  double distance = -1;
  std::string material;
};
Hit LookRay(const mjModel* m, mjData* d, const mjtNum from[3], const mjtNum dir[3]) {
  mjtByte look_only[mjNGROUP] = {0, 0, 0, 0, 0, 0};
  look_only[kLookGeomGroup] = 1;
  int geom = -1;
  Hit hit;
  hit.distance = mj_ray(m, d, from, dir, look_only, 1, -1, &geom);
  if (geom >= 0 && m->geom_matid[geom] >= 0) hit.material = mj_id2name(m, mjOBJ_MATERIAL, m->geom_matid[geom]);
  return hit;
}

TEST(TerrainLook, LookGeomsCollideWithNothingAndTheOtherGeomsAreUnchanged) {
  for (const SceneParams& p : EveryKind()) {
    const std::string dir = testing::ScratchDir();
    const Loaded on(WriteScene(p, dir + "/on", Robot()));
    const Loaded off(WriteScene(p, dir + "/off", Robot(), VideoLook::kOff));
    ASSERT_NE(on.m, nullptr);
    ASSERT_NE(off.m, nullptr);
    int look = 0, first_look = -1, last_terrain = -1;
    for (int g = 0; g < on.m->ngeom; ++g) {
      if (on.m->geom_group[g] == kLookGeomGroup) {
        EXPECT_EQ(on.m->geom_contype[g], 0) << Name(on.m, g);
        EXPECT_EQ(on.m->geom_conaffinity[g], 0) << Name(on.m, g);
        EXPECT_EQ(on.m->geom_bodyid[g], 0) << Name(on.m, g) << " is static, in the world body";
        if (first_look < 0) first_look = g;
        ++look;
        continue;
      }
      if (on.m->geom_bodyid[g] == 0) last_terrain = g;
      // the others, in order, are the geoms of the scene without the look
      const int o = g - look;
      ASSERT_LT(o, off.m->ngeom);
      EXPECT_EQ(Name(on.m, g), Name(off.m, o));
      EXPECT_EQ(on.m->geom_bodyid[g], off.m->geom_bodyid[o]);
      EXPECT_EQ(on.m->geom_type[g], off.m->geom_type[o]);
      EXPECT_EQ(on.m->geom_contype[g], off.m->geom_contype[o]);
      EXPECT_EQ(on.m->geom_conaffinity[g], off.m->geom_conaffinity[o]);
      EXPECT_EQ(on.m->geom_group[g], off.m->geom_group[o]);
      EXPECT_EQ(std::memcmp(on.m->geom_pos + 3 * g, off.m->geom_pos + 3 * o, 3 * sizeof(mjtNum)), 0);
      EXPECT_EQ(std::memcmp(on.m->geom_size + 3 * g, off.m->geom_size + 3 * o, 3 * sizeof(mjtNum)), 0);
      EXPECT_EQ(std::memcmp(on.m->geom_quat + 4 * g, off.m->geom_quat + 4 * o, 4 * sizeof(mjtNum)), 0);
      EXPECT_EQ(std::memcmp(on.m->geom_friction + 3 * g, off.m->geom_friction + 3 * o, 3 * sizeof(mjtNum)), 0);
    }
    EXPECT_GT(look, 0) << TerrainKind(p);
    EXPECT_EQ(on.m->ngeom - look, off.m->ngeom);
    EXPECT_GT(first_look, last_terrain) << "the colliding terrain keeps its ids";
    EXPECT_EQ(on.m->nbody, off.m->nbody);
    EXPECT_EQ(on.m->nv, off.m->nv);
    EXPECT_EQ(on.m->stat.meaninertia, off.m->stat.meaninertia);
    EXPECT_EQ(on.m->stat.meanmass, off.m->stat.meanmass);
  }
}

TEST(TerrainLook, EveryTerrainGeomHasATwinOfTheSameGeometry) {
  for (const SceneParams& p : EveryKind()) {
    const Loaded s(WriteScene(p, testing::ScratchDir(), Robot()));
    ASSERT_NE(s.m, nullptr);
    int twins = 0;
    for (int g = 0; g < s.m->ngeom; ++g) {
      if (s.m->geom_group[g] != kTerrainGeomGroup) continue;
      const int twin = mj_name2id(s.m, mjOBJ_GEOM, ("look_" + Name(s.m, g)).c_str());
      ASSERT_GE(twin, 0) << Name(s.m, g) << " has no look";
      EXPECT_EQ(s.m->geom_type[twin], s.m->geom_type[g]);
      for (int i = 0; i < 3; ++i) {
        EXPECT_EQ(s.m->geom_pos[3 * twin + i], s.m->geom_pos[3 * g + i]);
        EXPECT_EQ(s.m->geom_size[3 * twin + i], s.m->geom_size[3 * g + i]);
      }
      for (int i = 0; i < 4; ++i) EXPECT_EQ(s.m->geom_quat[4 * twin + i], s.m->geom_quat[4 * g + i]);
      ++twins;
    }
    EXPECT_GE(twins, 1) << TerrainKind(p);
  }
}

// the robot dropped across the terrain feature with its drives off: it falls, hits
// edges and slides; with the look it moves exactly as without
TEST(TerrainLook, PhysicsIsBitIdenticalWithAndWithoutTheLook) {
  for (const SceneParams& p : {Step(), Stairs(Direction::kUp), Stairs(Direction::kDown), Rubble(), SlantedInclined()}) {
    const std::string dir = testing::ScratchDir();
    const Loaded on(WriteScene(p, dir + "/on", Robot()));
    const Loaded off(WriteScene(p, dir + "/off", Robot(), VideoLook::kOff));
    ASSERT_NE(on.m, nullptr);
    ASSERT_NE(off.m, nullptr);
    int contacts = 0;
    for (const Loaded* s : {&on, &off}) {
      mj_resetDataKeyframe(s->m, s->d, mj_name2id(s->m, mjOBJ_KEY, "stand"));
      s->d->qpos[0] = 1.45;  // straddling the first edge
      s->d->qpos[2] += 0.25;
      s->d->qvel[1] = 0.3;
      s->d->qvel[5] = 0.8;
    }
    for (int step = 0; step < 1500; ++step) {
      mj_step(on.m, on.d);
      mj_step(off.m, off.d);
      contacts = std::max(contacts, on.d->ncon);
      ASSERT_EQ(on.d->ncon, off.d->ncon) << TerrainKind(p) << " step " << step;
    }
    EXPECT_GE(contacts, 3) << TerrainKind(p) << ": the robot reached the terrain";
    EXPECT_EQ(std::memcmp(on.d->qpos, off.d->qpos, on.m->nq * sizeof(mjtNum)), 0) << TerrainKind(p);
    EXPECT_EQ(std::memcmp(on.d->qvel, off.d->qvel, on.m->nv * sizeof(mjtNum)), 0) << TerrainKind(p);
  }
}

TEST(TerrainLook, StepUpHasADarkRiserAndANosingOnItsEdge) {
  const Loaded s(WriteScene(Step(), testing::ScratchDir(), Robot()));
  ASSERT_NE(s.m, nullptr);
  mj_forward(s.m, s.d);
  const mjtNum forward[3] = {1, 0, 0}, down[3] = {0, 0, -1};
  // towards the riser (edge at x = 1.5) at half its height: the panel, kEdgeStripThickness before it
  const mjtNum at_riser[3] = {0.5, 0.7, 0.075};
  const Hit riser = LookRay(s.m, s.d, at_riser, forward);
  EXPECT_NEAR(riser.distance, 1.0 - kEdgeStripThickness, 1e-9);
  EXPECT_EQ(riser.material, "look_riser");
  // from above, just past the edge: the nosing strip on the top
  const mjtNum above_edge[3] = {1.5 + 0.5 * kNosingWidth, -1.2, 1.0};
  const Hit nosing = LookRay(s.m, s.d, above_edge, down);
  EXPECT_NEAR(nosing.distance, 1.0 - 0.15 - kEdgeStripThickness, 1e-9);
  EXPECT_EQ(nosing.material, "look_nosing");
  // further on: the tread; before the edge: the checker ground
  const mjtNum on_tread[3] = {2.0, 0.0, 1.0}, on_ground[3] = {1.0, 0.0, 1.0};
  const Hit tread = LookRay(s.m, s.d, on_tread, down);
  EXPECT_NEAR(tread.distance, 1.0 - 0.15, 1e-9);
  EXPECT_EQ(tread.material, "look_tread_a");
  // (mj_ray takes planes whatever their group: the ground's two planes coincide)
  EXPECT_NEAR(LookRay(s.m, s.d, on_ground, down).distance, 1.0, 1e-9);
  const int ground = mj_name2id(s.m, mjOBJ_GEOM, "look_ground");
  ASSERT_GE(ground, 0);
  EXPECT_EQ(std::string(mj_id2name(s.m, mjOBJ_MATERIAL, s.m->geom_matid[ground])), "look_ground");
}

TEST(TerrainLook, StepDownHasItsRiserFacingAwayFromTheStart) {
  const Loaded s(WriteScene(Step(Direction::kDown), testing::ScratchDir(), Robot()));
  ASSERT_NE(s.m, nullptr);
  mj_forward(s.m, s.d);
  const mjtNum back[3] = {-1, 0, 0}, down[3] = {0, 0, -1};
  const mjtNum beyond[3] = {2.5, 0.3, 0.075};  // looking back at the edge at x = 1.5
  const Hit riser = LookRay(s.m, s.d, beyond, back);
  EXPECT_NEAR(riser.distance, 1.0 - kEdgeStripThickness, 1e-9);
  EXPECT_EQ(riser.material, "look_riser");
  const mjtNum above_edge[3] = {1.5 - 0.5 * kNosingWidth, 0.0, 1.0};
  EXPECT_EQ(LookRay(s.m, s.d, above_edge, down).material, "look_nosing");
}

TEST(TerrainLook, StairTreadsAlternateAndEveryEdgeHasANosing) {
  for (const Direction direction : {Direction::kUp, Direction::kDown}) {
    const SceneParams p = Stairs(direction);
    const Loaded s(WriteScene(p, testing::ScratchDir(), Robot()));
    ASSERT_NE(s.m, nullptr);
    mj_forward(s.m, s.d);
    const mjtNum down[3] = {0, 0, -1};
    std::string previous;
    for (int e = 0; e < p.stairs.count; ++e) {
      const double edge = p.stairs.distance + e * p.stairs.run;
      // the high side of the edge: beyond it going up, before it going down
      const double into = direction == Direction::kUp ? 1.0 : -1.0;
      const mjtNum on_nosing[3] = {edge + into * 0.5 * kNosingWidth, 0.5, 2.0};
      EXPECT_EQ(LookRay(s.m, s.d, on_nosing, down).material, "look_nosing") << ToString(direction) << " edge " << e;
      const mjtNum on_tread[3] = {edge + into * 0.15, 0.5, 2.0};
      const Hit tread = LookRay(s.m, s.d, on_tread, down);
      EXPECT_NE(tread.material.find("look_tread_"), std::string::npos) << tread.material;
      EXPECT_NE(tread.material, previous) << "edge " << e << ": neighbouring treads differ";
      previous = tread.material;
    }
  }
}

TEST(TerrainLook, RubbleBoxesComeInSeveralTints) {
  const Loaded s(WriteScene(Rubble(), testing::ScratchDir(), Robot()));
  ASSERT_NE(s.m, nullptr);
  std::set<int> materials;
  for (int g = 0; g < s.m->ngeom; ++g) {
    if (Name(s.m, g).rfind("look_rubble_", 0) == 0) {
      materials.insert(s.m->geom_matid[g]);
    }
  }
  EXPECT_EQ(materials.size(), static_cast<size_t>(kRubbleTints));
}

TEST(TerrainLook, InclinedStepEdgeStripsFollowTheSlab) {
  const SceneParams p = SlantedInclined();
  const Loaded s(WriteScene(p, testing::ScratchDir(), Robot()));
  ASSERT_NE(s.m, nullptr);
  mj_forward(s.m, s.d);
  const double yaw = 25.0 * M_PI / 180.0;
  const double nx = std::cos(yaw), ny = std::sin(yaw);
  // from above, just beyond the edge line: the nosing, kEdgeStripThickness over the top
  const mjtNum down[3] = {0, 0, -1};
  const double d = 1.5 + 0.5 * kNosingWidth;
  const mjtNum above[3] = {d * nx, d * ny, 1.0};
  const Hit nosing = LookRay(s.m, s.d, above, down);
  EXPECT_EQ(nosing.material, "look_nosing");
  const double top = 0.12 + 0.5 * kNosingWidth * std::tan(8.0 * M_PI / 180.0);
  EXPECT_NEAR(1.0 - nosing.distance, top + kEdgeStripThickness, 2e-3);
  // towards the edge along its normal, low: the riser panel
  const mjtNum before[3] = {0.5 * nx, 0.5 * ny, 0.05};
  const mjtNum normal[3] = {nx, ny, 0};
  const Hit riser = LookRay(s.m, s.d, before, normal);
  EXPECT_EQ(riser.material, "look_riser");
  // the face leans back with the incline: 7 cm below the top edge it lies further out
  EXPECT_NEAR(riser.distance, 1.0 + 0.07 * std::tan(8.0 * M_PI / 180.0), 5e-3);
}

}  // namespace
}  // namespace stride::scenes
