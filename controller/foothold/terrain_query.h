// Terrain query interface: what the walking controller asks of the perceived terrain
// (thesis ch. 2 map -> ch. 3 footholds, Sec 4.1 torso, swing clearance, ch. 5 friction cones).
//
// The foothold module does not depend on perception: the controller wires an adapter
// over a published map snapshot (app::MapTerrainQuery) behind this interface; tests use
// synthetic terrain. Positions are world-frame xy (the map's odom frame) [m], heights
// world z [m].
//
// Every implementation used by the controller must be real-time safe: no allocation,
// no blocking, no throw, and bounded work per call.
#pragma once

#include <Eigen/Core>
#include <limits>

namespace stride::foothold {

// Closest unsafe terrain along the segment p_start -> p_end.
struct UnsafeCellQuery {
  bool found = false;  // at least one unsafe cell lies on the segment
  // terrain edge estimate P_r_Edge (the cell boundary with the largest height change in
  // the first unsafe run along the segment) [m]
  Eigen::Vector2d p_world_edge = Eigen::Vector2d::Zero();
  double distance_to_edge_m = 0.0;  // |p_world_edge - p_start| [m]
  // where the segment enters the first unsafe cell (at or before the edge) [m]
  Eigen::Vector2d p_world_unsafe_entry = Eigen::Vector2d::Zero();
  double edge_height_change_m = 0.0;  // signed, + = terrain goes up along the segment [m]
};

// The terrain at one point (the cell that contains it).
struct TerrainSample {
  bool known = false;     // the map has a height here (observed or hole-filled); when
                          // false every other field keeps its default
  bool observed = false;  // measured by the camera (not hole-filled)
  double height_m = std::numeric_limits<double>::quiet_NaN();     // world z [m]
  double variance_m2 = std::numeric_limits<double>::quiet_NaN();  // of the height [m^2]
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();              // unit surface normal, n_z > 0
  double score = 0.0;                                             // foothold score s of eq 2.1, in [0, 1]
  bool safe = false;                                              // binary score of eq 2.2
};

// The highest terrain near a segment (swing clearance).
struct TerrainProfile {
  bool known = false;                                              // at least one known cell within the corridor
  double max_height_m = std::numeric_limits<double>::quiet_NaN();  // world z [m]
  Eigen::Vector2d p_world_max = Eigen::Vector2d::Zero();           // where it is [m]
  int unknown_cells = 0;                                           // cells of the corridor without a height
};

class TerrainQuery {
 public:
  virtual ~TerrainQuery() = default;

  virtual TerrainSample Sample(const Eigen::Vector2d& p_world) const = 0;

  // First unsafe terrain from p_world_start to p_world_end (cells visited in order).
  virtual UnsafeCellQuery ClosestUnsafe(const Eigen::Vector2d& p_world_start,
                                        const Eigen::Vector2d& p_world_end) const = 0;

  // Highest known terrain within corridor_radius_m (>= 0) of the segment
  // p_world_start -> p_world_end.
  virtual TerrainProfile MaxHeightAlong(const Eigen::Vector2d& p_world_start, const Eigen::Vector2d& p_world_end,
                                        double corridor_radius_m) const = 0;
};

}  // namespace stride::foothold
