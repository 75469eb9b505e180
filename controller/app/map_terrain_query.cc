#include "app/map_terrain_query.h"

#include <algorithm>
#include <cmath>
#include <cstdint>

namespace stride::app {
namespace {

using perception::SubmapLayers;
constexpr double kMaxCells = 1e9;  // [cells] farther coordinates cannot be cell indices

bool Usable(const SubmapLayers& L) { return L.size_x > 0 && L.size_y > 0 && L.resolution > 0.0 && !L.known.empty(); }

// p / res as a finite number that fits a cell index
bool GridCoordinates(const SubmapLayers& L, const Eigen::Vector2d& p, Eigen::Vector2d* g) {
  *g = p / L.resolution;
  return g->allFinite() && g->cwiseAbs().maxCoeff() < kMaxCells;
}

bool Known(const SubmapLayers& L, int i, int j) {
  return i >= 0 && j >= 0 && i < L.size_x && j < L.size_y && L.known.at<std::uint8_t>(i, j) != 0 &&
         std::isfinite(L.elevation.at<float>(i, j));
}

// the segment a + t d, t in [0, 1], with the reciprocals its distance tests need
struct Segment {
  Segment(const Eigen::Vector2d& a_in, const Eigen::Vector2d& b_in)
      : a(a_in),
        d(b_in - a_in),
        inv_length2(d.squaredNorm() > 0.0 ? 1.0 / d.squaredNorm() : 0.0),
        inv_d(1.0 / d.x(), 1.0 / d.y()) {}
  Eigen::Vector2d a, d;
  double inv_length2;     // 0 for a point
  Eigen::Vector2d inv_d;  // inf where d is 0 (unused there)
};

double PointSegmentDistance2(const Eigen::Vector2d& p, const Segment& s) {
  const double t = std::clamp((p - s.a).dot(s.d) * s.inv_length2, 0.0, 1.0);
  return (s.a + t * s.d - p).squaredNorm();
}

double PointBoxDistance2(const Eigen::Vector2d& p, const Eigen::Vector2d& lo, const Eigen::Vector2d& hi) {
  const double dx = std::max({lo.x() - p.x(), 0.0, p.x() - hi.x()});
  const double dy = std::max({lo.y() - p.y(), 0.0, p.y() - hi.y()});
  return dx * dx + dy * dy;
}

// the segment meets the box (Liang-Barsky clipping)
bool SegmentMeetsBox(const Segment& s, const Eigen::Vector2d& lo, const Eigen::Vector2d& hi) {
  double t0 = 0.0, t1 = 1.0;
  for (int k = 0; k < 2; ++k) {
    if (s.d[k] == 0.0) {
      if (s.a[k] < lo[k] || s.a[k] > hi[k]) return false;
      continue;
    }
    double ta = (lo[k] - s.a[k]) * s.inv_d[k], tb = (hi[k] - s.a[k]) * s.inv_d[k];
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
double SegmentBoxDistance2(const Segment& s, const Eigen::Vector2d& lo, const Eigen::Vector2d& hi) {
  if (SegmentMeetsBox(s, lo, hi)) return 0.0;
  double best = std::min(PointBoxDistance2(s.a, lo, hi), PointBoxDistance2(s.a + s.d, lo, hi));
  for (const Eigen::Vector2d& corner : {lo, hi, Eigen::Vector2d(lo.x(), hi.y()), Eigen::Vector2d(hi.x(), lo.y())}) {
    best = std::min(best, PointSegmentDistance2(corner, s));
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
  q.p_world_unsafe_entry = r.p_odom_unsafe_entry;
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
  if (i_lo > i_hi || j_lo > j_hi) return profile;  // the corridor misses the submap
  const Segment segment(a, b);
  const double r2 = radius * radius;
  // the cells of a row (strip of x) in the corridor are contiguous (the corridor is
  // convex), so per row only the two ends are searched with the exact test, starting
  // from the previous row's ends; every cell between them is in
  auto in_corridor = [&](int i, int j) {
    const Eigen::Vector2d lo((L.min_index_x + i) * res, (L.min_index_y + j) * res);
    return SegmentBoxDistance2(segment, lo, lo + Eigen::Vector2d(res, res)) <= r2;
  };
  int left = j_lo, right = j_hi;  // previous row's ends (a guess)
  float best = 0.0f;
  for (int i = i_lo; i <= i_hi; ++i) {
    // a cell of this row in the corridor if there is one: the one holding the segment
    // point whose x is nearest the strip's centre (within r of it, as the strip lies in
    // the corridor's bounding box), clamped to the submap
    const double x_centre = (L.min_index_x + i + 0.5) * res;
    const double t = segment.d.x() != 0.0 ? std::clamp((x_centre - a.x()) * segment.inv_d.x(), 0.0, 1.0) : 0.5;
    const double y_seed = a.y() + t * segment.d.y();
    const int seed = std::clamp(static_cast<int>(std::floor(y_seed / res)) - L.min_index_y, j_lo, j_hi);
    if (!in_corridor(i, seed)) continue;  // the row's run lies beyond the submap
    // left end: from the previous one towards the seed or outwards
    left = std::clamp(left, j_lo, seed);
    if (in_corridor(i, left)) {
      while (left > j_lo && in_corridor(i, left - 1)) --left;
    } else {
      while (!in_corridor(i, left + 1)) ++left;
      ++left;
    }
    right = std::clamp(right, seed, j_hi);
    if (in_corridor(i, right)) {
      while (right < j_hi && in_corridor(i, right + 1)) ++right;
    } else {
      while (!in_corridor(i, right - 1)) --right;
      --right;
    }
    const auto* known = L.known.ptr<std::uint8_t>(i);
    const float* elevation = L.elevation.ptr<float>(i);
    for (int j = left; j <= right; ++j) {
      if (!known[j] || !std::isfinite(elevation[j])) {
        ++profile.unknown_cells;
        continue;
      }
      if (!profile.known || elevation[j] > best) {
        profile.known = true;
        best = elevation[j];
        profile.p_world_max = {x_centre, (L.min_index_y + j + 0.5) * res};
      }
    }
  }
  if (profile.known) profile.max_height_m = best;
  return profile;
}

}  // namespace stride::app
