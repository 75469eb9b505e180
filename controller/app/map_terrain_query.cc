#include "app/map_terrain_query.h"

#include <algorithm>
#include <cmath>
#include <cstdint>

namespace stride::app {
namespace {

using perception::SubmapLayers;
constexpr double kMaxCells = 1e9;  // [cells] farther coordinates cannot be cell indices

bool Usable(const SubmapLayers& L) {
  return L.size_x > 0 && L.size_y > 0 && L.resolution > 0.0 && !L.known.empty();
}

// p / res as a finite number that fits a cell index
bool GridCoordinates(const SubmapLayers& L, const Eigen::Vector2d& p, Eigen::Vector2d* g) {
  *g = p / L.resolution;
  return g->allFinite() && g->cwiseAbs().maxCoeff() < kMaxCells;
}

bool Known(const SubmapLayers& L, int i, int j) {
  return i >= 0 && j >= 0 && i < L.size_x && j < L.size_y && L.known.at<std::uint8_t>(i, j) != 0 &&
         std::isfinite(L.elevation.at<float>(i, j));
}

double PointSegmentDistance2(const Eigen::Vector2d& p, const Eigen::Vector2d& a, const Eigen::Vector2d& d) {
  const double length2 = d.squaredNorm();
  const double t = length2 > 0.0 ? std::clamp((p - a).dot(d) / length2, 0.0, 1.0) : 0.0;
  return (a + t * d - p).squaredNorm();
}

double PointBoxDistance2(const Eigen::Vector2d& p, const Eigen::Vector2d& lo, const Eigen::Vector2d& hi) {
  const double dx = std::max({lo.x() - p.x(), 0.0, p.x() - hi.x()});
  const double dy = std::max({lo.y() - p.y(), 0.0, p.y() - hi.y()});
  return dx * dx + dy * dy;
}

// the segment a + t d, t in [0, 1], meets the box (Liang-Barsky clipping)
bool SegmentMeetsBox(const Eigen::Vector2d& a, const Eigen::Vector2d& d, const Eigen::Vector2d& lo,
                     const Eigen::Vector2d& hi) {
  double t0 = 0.0, t1 = 1.0;
  for (int k = 0; k < 2; ++k) {
    if (d[k] == 0.0) {
      if (a[k] < lo[k] || a[k] > hi[k]) return false;
      continue;
    }
    double ta = (lo[k] - a[k]) / d[k], tb = (hi[k] - a[k]) / d[k];
    if (ta > tb) std::swap(ta, tb);
    t0 = std::max(t0, ta);
    t1 = std::min(t1, tb);
    if (t0 > t1) return false;
  }
  return true;
}

// squared distance between the segment and an axis-aligned box: 0 if they meet, else
// attained at an endpoint against the box or at a box corner against the segment (two
// disjoint convex polygons)
double SegmentBoxDistance2(const Eigen::Vector2d& a, const Eigen::Vector2d& d, const Eigen::Vector2d& lo,
                           const Eigen::Vector2d& hi) {
  if (SegmentMeetsBox(a, d, lo, hi)) return 0.0;
  double best = std::min(PointBoxDistance2(a, lo, hi), PointBoxDistance2(a + d, lo, hi));
  for (const Eigen::Vector2d& corner : {lo, hi, Eigen::Vector2d(lo.x(), hi.y()), Eigen::Vector2d(hi.x(), lo.y())}) {
    best = std::min(best, PointSegmentDistance2(corner, a, d));
  }
  return best;
}

}  // namespace

foothold::TerrainSample MapTerrainQuery::Sample(const Eigen::Vector2d& p) const {
  foothold::TerrainSample s;
  const SubmapLayers& L = snapshot_.layers;
  Eigen::Vector2d g;
  if (!Usable(L) || !GridCoordinates(L, p, &g)) return s;
  // the containing cell
  const int i = static_cast<int>(std::floor(g.x())) - L.min_index_x;
  const int j = static_cast<int>(std::floor(g.y())) - L.min_index_y;
  if (!Known(L, i, j)) return s;
  s.known = true;
  s.observed = L.observed.at<std::uint8_t>(i, j) != 0;
  s.height_m = L.elevation.at<float>(i, j);
  s.variance_m2 = L.variance.at<float>(i, j);
  const Eigen::Vector3d n(L.normal_x.at<float>(i, j), L.normal_y.at<float>(i, j), L.normal_z.at<float>(i, j));
  if (n.allFinite() && n.z() > 0.0) s.normal = n.normalized();
  s.score = L.score.at<float>(i, j);
  s.safe = L.binary.at<std::uint8_t>(i, j) != 0;
  // bilinear height between the four cell centres around p, where all four are known
  const double ux = g.x() - 0.5, uy = g.y() - 0.5;
  const double fx = std::floor(ux), fy = std::floor(uy);
  const int i0 = static_cast<int>(fx) - L.min_index_x, j0 = static_cast<int>(fy) - L.min_index_y;
  if (Known(L, i0, j0) && Known(L, i0 + 1, j0) && Known(L, i0, j0 + 1) && Known(L, i0 + 1, j0 + 1)) {
    const double ax = ux - fx, ay = uy - fy;
    const double h00 = L.elevation.at<float>(i0, j0), h10 = L.elevation.at<float>(i0 + 1, j0);
    const double h01 = L.elevation.at<float>(i0, j0 + 1), h11 = L.elevation.at<float>(i0 + 1, j0 + 1);
    s.height_m = (1.0 - ax) * ((1.0 - ay) * h00 + ay * h01) + ax * ((1.0 - ay) * h10 + ay * h11);
  }
  return s;
}

foothold::UnsafeCellQuery MapTerrainQuery::ClosestUnsafe(const Eigen::Vector2d& p_start,
                                                         const Eigen::Vector2d& p_end) const {
  foothold::UnsafeCellQuery q;
  if (!Usable(snapshot_.layers)) return q;
  const perception::UnsafeSearchResult r =
      perception::FindClosestUnsafe(snapshot_.layers, snapshot_.config, p_start, p_end);
  if (!r.found) return q;
  q.found = true;
  q.p_world_edge = r.p_odom_edge;
  q.distance_to_edge_m = r.distance_to_edge_m;
  q.edge_height_change_m = r.edge_height_change_m;
  return q;
}

foothold::TerrainProfile MapTerrainQuery::MaxHeightAlong(const Eigen::Vector2d& a, const Eigen::Vector2d& b,
                                                         double corridor_radius_m) const {
  foothold::TerrainProfile profile;
  const SubmapLayers& L = snapshot_.layers;
  const double radius = corridor_radius_m >= 0.0 ? corridor_radius_m : 0.0;  // NaN, < 0: the segment
  const Eigen::Vector2d reach(radius, radius);
  Eigen::Vector2d g_lo, g_hi;
  if (!Usable(L) || !std::isfinite(radius) || !GridCoordinates(L, a.cwiseMin(b) - reach, &g_lo) ||
      !GridCoordinates(L, a.cwiseMax(b) + reach, &g_hi)) {
    return profile;
  }
  const double res = L.resolution;
  // the corridor's bounding box in cells, within the submap
  const int i_lo = std::max(static_cast<int>(std::floor(g_lo.x())) - L.min_index_x, 0);
  const int i_hi = std::min(static_cast<int>(std::floor(g_hi.x())) - L.min_index_x, L.size_x - 1);
  const int j_lo = std::max(static_cast<int>(std::floor(g_lo.y())) - L.min_index_y, 0);
  const int j_hi = std::min(static_cast<int>(std::floor(g_hi.y())) - L.min_index_y, L.size_y - 1);
  const Eigen::Vector2d d = b - a;
  const double r2 = radius * radius;
  // a cell whose centre is nearer than radius - half diagonal lies in the corridor, one
  // farther than radius + half diagonal does not; only the cells between need the exact
  // segment-to-square distance
  const double half_diagonal = 0.5 * std::sqrt(2.0) * res;
  const double inner = radius - half_diagonal, outer = radius + half_diagonal;
  const double inner2 = inner > 0.0 ? inner * inner : -1.0, outer2 = outer * outer;
  float best = 0.0f;
  for (int i = i_lo; i <= i_hi; ++i) {
    const double x_lo = (L.min_index_x + i) * res;
    const auto* known = L.known.ptr<std::uint8_t>(i);
    const float* elevation = L.elevation.ptr<float>(i);
    for (int j = j_lo; j <= j_hi; ++j) {
      const double y_lo = (L.min_index_y + j) * res;
      const Eigen::Vector2d centre(x_lo + 0.5 * res, y_lo + 0.5 * res);
      const double centre2 = PointSegmentDistance2(centre, a, d);
      if (centre2 > outer2) continue;
      if (centre2 > inner2 &&
          SegmentBoxDistance2(a, d, {x_lo, y_lo}, {x_lo + res, y_lo + res}) > r2) {
        continue;
      }
      if (!known[j] || !std::isfinite(elevation[j])) {
        ++profile.unknown_cells;
        continue;
      }
      if (!profile.known || elevation[j] > best) {
        profile.known = true;
        best = elevation[j];
        profile.p_world_max = centre;
      }
    }
  }
  if (profile.known) profile.max_height_m = best;
  return profile;
}

}  // namespace stride::app
