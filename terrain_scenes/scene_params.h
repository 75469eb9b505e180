// Parameters of a terrain scene, as given in a scenario's `scene:` section.
// All lengths in metres, angles in degrees in YAML (radians nowhere here), heights
// measured from the flat ground at z = 0. The robot walks along +x from x = 0.
// Steps, slanted steps and stairs go up along +x by default; `direction: down` turns
// them round: the robot starts on the raised part and walks down at the edge(s).
#pragma once

#include <cstdint>
#include <string>

#include "config/strict_yaml.h"

namespace stride::scenes {

enum class TerrainType { kFlat, kStep, kSlantedStep, kRubble, kStairs };

const char* ToString(TerrainType type);

// Which way the terrain goes at an edge, walking along +x.
enum class Direction { kUp, kDown };

const char* ToString(Direction direction);

// up:   a block of height `height` whose front edge is `distance` ahead of the origin;
//       it extends `length` beyond the edge (the ground z = 0 lies before it).
// down: a platform of height `height` that ends at the edge `distance` ahead; it
//       extends `length` back from the edge (towards and behind the origin, where the
//       robot starts on it), the ground z = 0 lies beyond the edge.
struct StepParams {
  double height = 0.15;   // m, (0, 2]
  double distance = 1.5;  // m, from the origin to the edge (along x), [-50, 50]
  double width = 4.0;     // m, along the edge, (0, 100]
  double length = 3.0;    // m, depth of the block away from the edge, (0, 100]
  Direction direction = Direction::kUp;
};

// A step whose edge is rotated by `angle_deg` about z from being perpendicular to
// the walking direction; the top may rise away from the edge by `incline_deg`.
// `distance` is measured from the origin to the edge line perpendicular to it, so the
// edge crosses the x axis at distance / cos(angle). Down: the platform lies on the
// origin's side of the edge line (StepParams).
struct SlantedStepParams {
  StepParams step;
  double angle_deg = 20.0;   // deg, edge yaw relative to the y axis, (-80, 80)
  double incline_deg = 0.0;  // deg, slope of the top surface away from the edge, (-45, 45)
};

// Seeded random static boxes on flat ground inside a rectangle.
struct RubbleParams {
  int count = 40;
  double x_min = 0.8, x_max = 3.0, y_min = -1.0, y_max = 1.0;  // m, region of box centres
  double size_min = 0.1, size_max = 0.3;                       // m, box footprint edge
  double height_min = 0.02, height_max = 0.08;                 // m, box top above ground
};

// up:   `count` steps of `rise` and `run`, the first edge `distance` ahead, then the
//       top landing (`landing` long) at count * rise.
// down: the top landing at count * rise ends at the first edge `distance` ahead (it
//       extends `landing` back from it, under the robot's start), then count - 1 treads
//       of `run`, each `rise` lower, and the last edge (distance + (count - 1) * run)
//       down to the ground z = 0.
struct StairsParams {
  int count = 4;          // [1, 50]
  double rise = 0.12;     // m, (0, 1]
  double run = 0.30;      // m, (0, 5]
  double width = 2.0;     // m, (0, 100]
  double distance = 1.5;  // m, [-50, 50]
  double landing = 2.0;   // m, length of the top landing, [0, 100]
  Direction direction = Direction::kUp;
};

struct SceneParams {
  TerrainType type = TerrainType::kFlat;
  StepParams step;
  SlantedStepParams slanted_step;
  RubbleParams rubble;
  StairsParams stairs;
  std::uint32_t seed = 1;      // randomness of rubble and of the texture
  int offscreen_width = 640;   // px, offscreen buffer (video and cameras must fit), [16, 4096]
  int offscreen_height = 480;  // px, [16, 4096]
};

// "flat", "step_up", "step_down", "slanted_step_up", "slanted_step_down", "rubble",
// "stairs_up", "stairs_down": the kind of terrain, for summaries by kind.
std::string TerrainKind(const SceneParams& params);

// Reads a `scene:` map strictly: `type` and exactly the section that type needs
// (flat needs none). `seed` comes from the scenario, not from this map.
SceneParams ReadSceneParams(const config::StrictMap& map, std::uint32_t seed);

}  // namespace stride::scenes
