// foothold::TerrainQuery over one published map snapshot (app/map_service.h), so the
// foothold, torso and swing code ask the perceived terrain without depending on
// perception. The world frame of the queries is the map's odom frame.
//
// Sample(p): the cell that contains p (global index floor(p / res)) gives known,
//   observed, variance, normal, score and safe. The height is bilinear in the four cell
//   centres around p when all four are known (exact on planes, continuous across cell
//   boundaries), otherwise the containing cell's height. The normal is the cell's PCA
//   normal; a known cell without one (too few known cells around it: it also has score
//   0 and is unsafe) answers +z. Outside the submap or at an unknown cell: known = false
//   and every other field at its default.
// ClosestUnsafe(a, b): perception::FindClosestUnsafe on the snapshot's layers and
//   config (the same code as perception::MapProcessor::FindClosestUnsafe); found is
//   false when the search reached no unsafe cell before b or before leaving the submap.
// MaxHeightAlong(a, b, r): every cell of the submap whose square intersects the corridor
//   {p : dist(p, segment ab) <= r} (exact: the segment-to-square distance), the highest
//   known one reported at its cell centre; unknown_cells counts the corridor's cells in
//   the submap without a height (cells beyond the submap are not visited: the 3 x 3 m
//   submap around the robot holds every swing path). Work: the cells of the corridor's
//   bounding box within the submap.
// Every query is real-time safe: no allocation, no lock, no throw; non-finite inputs
// answer "unknown" / "not found". The snapshot must outlive the query object and stay
// unchanged while it is used (a MapReader's snapshot does until that reader's next
// Acquire()).
#pragma once

#include "app/map_service.h"
#include "foothold/terrain_query.h"

namespace stride::app {

class MapTerrainQuery final : public foothold::TerrainQuery {
 public:
  explicit MapTerrainQuery(const MapSnapshot& snapshot) : snapshot_(snapshot) {}

  foothold::TerrainSample Sample(const Eigen::Vector2d& p_world) const override;
  foothold::UnsafeCellQuery ClosestUnsafe(const Eigen::Vector2d& p_world_start,
                                          const Eigen::Vector2d& p_world_end) const override;
  foothold::TerrainProfile MaxHeightAlong(const Eigen::Vector2d& p_world_start, const Eigen::Vector2d& p_world_end,
                                          double corridor_radius_m) const override;

  const MapSnapshot& snapshot() const { return snapshot_; }

 private:
  const MapSnapshot& snapshot_;
};

}  // namespace stride::app
