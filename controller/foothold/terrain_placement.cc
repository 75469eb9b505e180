#include "foothold/terrain_placement.h"

#include <cmath>
#include <numbers>

namespace stride::foothold {

const char* ToString(TerrainPlacement placement) {
  switch (placement) {
    case TerrainPlacement::kBlind: return "blind";
    case TerrainPlacement::kOnSafeCell: return "safe";
    case TerrainPlacement::kMovedToSafe: return "moved_to_safe";
    case TerrainPlacement::kUnsafe: return "unsafe";
    case TerrainPlacement::kUnknownHeight: return "unknown_height";
  }
  return "?";
}

PlacedFoothold PlaceOnTerrain(const TerrainQuery* terrain, const Eigen::Vector3d& p_world_foothold,
                              const Eigen::Vector2d& p_world_disc_centre, double disc_radius_m,
                              const PlacementParams& params) {
  PlacedFoothold out;
  out.p_world = p_world_foothold;
  if (terrain == nullptr) return out;
  const Eigen::Vector2d p0 = p_world_foothold.head<2>();
  const TerrainSample here = terrain->Sample(p0);
  if (!here.known || !std::isfinite(here.height_m)) {
    out.placement = TerrainPlacement::kUnknownHeight;
    return out;
  }
  out.p_world.z() = here.height_m + params.foot_radius_m;
  out.normal = here.normal;
  if (here.safe) {
    out.placement = TerrainPlacement::kOnSafeCell;
    return out;
  }
  out.placement = TerrainPlacement::kUnsafe;
  if (!(params.search_step_m > 0.0) || params.ring_directions < 1) return out;
  const int rings = static_cast<int>(std::ceil(params.max_shift_m / params.search_step_m - 1e-9));
  const double r2_disc = disc_radius_m * disc_radius_m;
  for (int k = 1; k <= rings; ++k) {
    const double radius = k * params.search_step_m;
    for (int d = 0; d < params.ring_directions; ++d) {
      const double angle = 2.0 * std::numbers::pi * d / params.ring_directions;
      const Eigen::Vector2d p = p0 + radius * Eigen::Vector2d(std::cos(angle), std::sin(angle));
      if ((p - p_world_disc_centre).squaredNorm() > r2_disc) continue;
      const TerrainSample s = terrain->Sample(p);
      if (!s.known || !s.safe || !std::isfinite(s.height_m)) continue;
      out.p_world = {p.x(), p.y(), s.height_m + params.foot_radius_m};
      out.normal = s.normal;
      out.placement = TerrainPlacement::kMovedToSafe;
      out.shift_m = radius;
      return out;
    }
  }
  return out;
}

}  // namespace stride::foothold
