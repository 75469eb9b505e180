// The video look of a terrain scene: what a person watching the video sees, apart
// from what the robot touches and its cameras see.
//
// Every terrain geom that collides (group kTerrainGeomGroup, the seeded noise texture
// stereo matching needs) gets a twin of the same box in group kLookGeomGroup with a
// tint of its own: the ground a grey checker (0.5 m squares), a step and every second
// stair tread blue and the others light blue, rubble boxes in six tints. Each edge the
// robot climbs or descends gets a dark riser panel over its exposed face and a yellow
// nosing strip along the top (kEdgeStripThickness proud of the surfaces).
//
// Look geoms have contype = conaffinity = 0 (no contacts) and sit in the world body
// (no mass, no body), so the physics is that of the scene without them. They follow
// the colliding terrain geoms, which keep their ids (the robot's geoms come after the
// world body's and move up by their number: the simulator finds geoms by name). The
// depth camera renders groups 0-2 and the terrain rays take group 0 (and every plane:
// mj_ray's rule; the two ground planes coincide), so neither sees the look; the video
// renders groups 1-3: the robot and the look, not the noise-textured terrain.
// Writes MJCF text; no I/O.
#pragma once

#include <sstream>
#include <string>

#include "terrain_scenes/terrain_box.h"

namespace stride::scenes {

inline constexpr int kTerrainGeomGroup = 0;           // colliding terrain: physics, sensors, rays
inline constexpr int kLookGeomGroup = 3;              // the video look: rendered by the video only
inline constexpr double kEdgeStripThickness = 0.002;  // m, riser panel and nosing strip
inline constexpr double kNosingWidth = 0.04;          // m, along the tread from the edge
inline constexpr int kRubbleTints = 6;

enum class LookTint { kTreadA, kTreadB };

class TerrainLook {
 public:
  // `<texture>` and `<material>` elements for the look, inside `<asset>`.
  static std::string Assets();
  // The `terrain_look` default class, inside `<default>`.
  static std::string DefaultClass();

  // A twin of `box` in a step / stair tint, or in rubble tint `index % kRubbleTints`.
  void Twin(const TerrainBox& box, LookTint tint);
  void RubbleTwin(const TerrainBox& box, int index);
  // The edge at the box's -x face (box frame) with its top at +z: a riser panel over
  // the top `exposed_height` of that face and a nosing strip along the top.
  void Edge(const TerrainBox& box, double exposed_height);

  // The ground's checker plane, then every twin and edge added, in that order; each
  // look geom is named "look_<terrain geom>[_riser|_nosing]".
  std::string Geoms() const;

 private:
  void Write(const TerrainBox& box, const std::string& material);
  std::ostringstream out_;
};

}  // namespace stride::scenes
