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

namespace {

bool SafeWithClearance(const TerrainQuery& terrain, const Eigen::Vector2d& p, const TerrainSample& at_p,
                       double clearance) {
  if (!at_p.known || !at_p.safe || !std::isfinite(at_p.height_m)) return false;
  if (!(clearance > 0.0)) return true;
  constexpr int kDirections = 8;
  for (int d = 0; d < kDirections; ++d) {
    const double angle = 2.0 * std::numbers::pi * d / kDirections;
    const TerrainSample s = terrain.Sample(p + clearance * Eigen::Vector2d(std::cos(angle), std::sin(angle)));
    if (!s.known || !s.safe) return false;
  }
  return true;
}

// the nearest ring point within the disc that is safe with `clearance` (see the header)
bool SearchSafe(const TerrainQuery& terrain, const Eigen::Vector2d& p0, const Eigen::Vector2d& disc_centre,
                double disc_radius_m, const PlacementParams& params, double clearance, PlacedFoothold* out) {
  if (!(params.search_step_m > 0.0) || params.ring_directions < 1) return false;
  const int rings = static_cast<int>(std::ceil(params.max_shift_m / params.search_step_m - 1e-9));
  const double r2_disc = disc_radius_m * disc_radius_m;
  for (int k = 1; k <= rings; ++k) {
    const double radius = k * params.search_step_m;
    for (int d = 0; d < params.ring_directions; ++d) {
      const double angle = 2.0 * std::numbers::pi * d / params.ring_directions;
      const Eigen::Vector2d p = p0 + radius * Eigen::Vector2d(std::cos(angle), std::sin(angle));
      if ((p - disc_centre).squaredNorm() > r2_disc) continue;
      const TerrainSample s = terrain.Sample(p);
      if (!SafeWithClearance(terrain, p, s, clearance)) continue;
      out->p_world = {p.x(), p.y(), s.height_m + params.foot_radius_m};
      out->normal = s.normal;
      out->placement = TerrainPlacement::kMovedToSafe;
      out->shift_m = radius;
      return true;
    }
  }
  return false;
}

}  // namespace

bool SafeWithClearance(const TerrainQuery& terrain, const Eigen::Vector2d& p_world, double clearance_m) {
  return SafeWithClearance(terrain, p_world, terrain.Sample(p_world), clearance_m);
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
  // with the clearance first; where nothing within reach has it, the cells alone
  const bool with_clearance = params.clearance_m > 0.0;
  for (const double clearance : {params.clearance_m, 0.0}) {
    if (SafeWithClearance(*terrain, p0, here, clearance)) {
      out.placement = TerrainPlacement::kOnSafeCell;
      return out;
    }
    if (SearchSafe(*terrain, p0, p_world_disc_centre, disc_radius_m, params, clearance, &out)) return out;
    if (!with_clearance) break;
  }
  out.placement = TerrainPlacement::kUnsafe;
  return out;
}

}  // namespace stride::foothold
