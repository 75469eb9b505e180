// Terrain query interface used by the foothold terrain correction (thesis 3.3.1).
//
// The foothold module does not depend on perception: the controller wires an adapter
// (e.g. over perception::MapProcessor::FindClosestUnsafe) behind this interface; tests
// use synthetic terrain. Positions are world-frame xy (the map's odom frame) [m].
#pragma once

#include <Eigen/Core>

namespace stride::foothold {

// Closest unsafe terrain along the segment p_start -> p_end.
struct UnsafeCellQuery {
  bool found = false;  // at least one unsafe cell lies on the segment
  // terrain edge estimate P_r_Edge (the cell boundary with the largest height change in
  // the first unsafe run along the segment) [m]
  Eigen::Vector2d p_world_edge = Eigen::Vector2d::Zero();
  double distance_to_edge_m = 0.0;    // |p_world_edge - p_start| [m]
  double edge_height_change_m = 0.0;  // signed, + = terrain goes up along the segment [m]
};

class TerrainQuery {
 public:
  virtual ~TerrainQuery() = default;
  // Must be real-time safe in implementations used by the controller: no allocation,
  // no blocking, no throw. Called up to once per leg per foothold computation.
  virtual UnsafeCellQuery ClosestUnsafe(const Eigen::Vector2d& p_world_start,
                                        const Eigen::Vector2d& p_world_end) const = 0;
};

}  // namespace stride::foothold
