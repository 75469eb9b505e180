// Footholds on the perceived terrain (thesis Sec 3.3 closing step): the foothold QP works in
// the virtual plane; the planned touch-down takes its height from the elevation map, and
// a foothold on an unsafe cell (binary score of eq 2.2 = 0) moves to the nearest safe
// cell that stays inside the leg's kinematic disc.
//
// A point is safe when its cell is, and with clearance_m > 0 also the cells at
// clearance_m in 8 directions around it (a foot needs room: a foot centre on the last
// safe cell before a tread's edge slides off under a trailing leg's push); where no
// point within reach has the clearance, the search is repeated on the cells alone.
// Search: rings of radius k * search_step_m (k = 1..ceil(max_shift_m / step)), each with
// ring_directions evenly spaced points (starting along +x), nearest ring first; the first
// safe point of the nearest ring whose distance to the disc centre is at most
// disc_radius_m wins (ties: the lowest direction index). Bounded work: at most
// 2 x 9 (1 + rings * ring_directions) TerrainQuery::Sample calls.
// Real-time safe: no allocation, no throw.
#pragma once

#include <Eigen/Core>

#include "foothold/terrain_query.h"

namespace stride::foothold {

enum class TerrainPlacement : int {
  kBlind = 0,          // no terrain query: the plane height is kept
  kOnSafeCell = 1,     // the QP foothold lies on a safe cell
  kMovedToSafe = 2,    // moved to the nearest safe cell within the disc
  kUnsafe = 3,         // no safe cell within reach: kept where it was (counted)
  kUnknownHeight = 4,  // the map has no height there: the plane height is kept (flagged)
};
const char* ToString(TerrainPlacement placement);

struct PlacementParams {
  double search_step_m = 0.02;  // ring spacing [m] > 0 (about the map resolution)
  double max_shift_m = 0.08;    // farthest move [m] >= 0
  int ring_directions = 16;     // points per ring, >= 4
  double foot_radius_m = 0.0;   // targets are foot centres: this far above the surface [m]
  double clearance_m = 0.0;     // safe terrain needed around a foot centre [m] >= 0
};

struct PlacedFoothold {
  // the touch-down target [m]: the foot centre, foot_radius_m above the map surface
  Eigen::Vector3d p_world = Eigen::Vector3d::Zero();
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();  // map normal there (UnitZ if unknown)
  TerrainPlacement placement = TerrainPlacement::kBlind;
  double shift_m = 0.0;  // horizontal move to the safe cell [m]
};

// The cell at p_world is known and safe, and so are the cells at clearance_m in 8
// directions around it (clearance_m <= 0: the cell alone).
bool SafeWithClearance(const TerrainQuery& terrain, const Eigen::Vector2d& p_world, double clearance_m);

// p_world_foothold: the QP foothold (z = plane height); p_world_disc_centre /
// disc_radius_m: where the leg can reach (world xy). `terrain` may be null (kBlind).
PlacedFoothold PlaceOnTerrain(const TerrainQuery* terrain, const Eigen::Vector3d& p_world_foothold,
                              const Eigen::Vector2d& p_world_disc_centre, double disc_radius_m,
                              const PlacementParams& params);

}  // namespace stride::foothold
