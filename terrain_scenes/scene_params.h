// Parameters of a terrain scene, as given in a scenario's `scene:` section.
// All lengths in metres, angles in degrees in YAML (radians nowhere here), heights
// measured from the flat ground at z = 0. The robot walks along +x from x = 0.
#pragma once

#include <cstdint>
#include <string>

#include "config/strict_yaml.h"

namespace stride::scenes {

enum class TerrainType { kFlat, kStep, kSlantedStep, kRubble, kStairs };

const char* ToString(TerrainType type);

// A block of height `height` whose front edge is `distance` ahead of the origin.
struct StepParams {
  double height = 0.15;    // m, (0, 2]
  double distance = 1.5;   // m, from the origin to the edge (along x), [-50, 50]
  double width = 4.0;      // m, along the edge, (0, 100]
  double length = 3.0;     // m, depth of the block away from the edge, (0, 100]
};

// A step whose edge is rotated by `angle_deg` about z from being perpendicular to
// the walking direction; the top may rise away from the edge by `incline_deg`.
struct SlantedStepParams {
  StepParams step;
  double angle_deg = 20.0;    // deg, edge yaw relative to the y axis, (-80, 80)
  double incline_deg = 0.0;   // deg, slope of the top surface away from the edge, (-45, 45)
};

// Seeded random static boxes on flat ground inside a rectangle.
struct RubbleParams {
  int count = 40;
  double x_min = 0.8, x_max = 3.0, y_min = -1.0, y_max = 1.0;  // m, region of box centres
  double size_min = 0.1, size_max = 0.3;                       // m, box footprint edge
  double height_min = 0.02, height_max = 0.08;                 // m, box top above ground
};

// `count` steps of `rise` and `run`, the first edge `distance` ahead, then a landing.
struct StairsParams {
  int count = 4;
  double rise = 0.12;      // m
  double run = 0.30;       // m
  double width = 2.0;      // m
  double distance = 1.5;   // m
  double landing = 2.0;    // m, length of the top landing
};

struct SceneParams {
  TerrainType type = TerrainType::kFlat;
  StepParams step;
  SlantedStepParams slanted_step;
  RubbleParams rubble;
  StairsParams stairs;
  std::uint32_t seed = 1;       // randomness of rubble and of the texture
  int offscreen_width = 640;    // px, offscreen buffer (video and cameras must fit), [16, 4096]
  int offscreen_height = 480;   // px, [16, 4096]
};

// Reads a `scene:` map strictly: `type` and exactly the section that type needs
// (flat needs none). `seed` comes from the scenario, not from this map.
SceneParams ReadSceneParams(const config::StrictMap& map, std::uint32_t seed);

}  // namespace stride::scenes
