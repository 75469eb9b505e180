// Unsafe-cell search along a segment over processed layers (map_processing.h), for
// foothold generation (Sec 3.3.1): exact grid traversal, first unsafe cell and the
// terrain edge. MapProcessor::FindClosestUnsafe and the controller's map snapshot query
// (app::MapTerrainQuery) both run this function.
#include "perception/map_processing.h"

#include <Eigen/Core>
#include <cmath>
#include <limits>

namespace stride::perception {
namespace {
constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();
constexpr double kMaxGridCoordinate = 1e6;  // [cells] farther points: nothing to search

bool IsUnsafe(const SubmapLayers& L, bool unknown_is_unsafe, int i, int j, bool* unknown) {
  *unknown = L.known.at<std::uint8_t>(i, j) == 0;
  if (*unknown) return unknown_is_unsafe;
  return L.binary.at<std::uint8_t>(i, j) == 0;
}

bool UsableGridPoint(const Eigen::Vector2d& g) { return g.allFinite() && g.cwiseAbs().maxCoeff() < kMaxGridCoordinate; }
}  // namespace

UnsafeSearchResult MapProcessor::FindClosestUnsafe(const Eigen::Vector2d& p_start, const Eigen::Vector2d& p_end) const {
  if (!configured_) return {};
  return perception::FindClosestUnsafe(layers_, config_, p_start, p_end);
}

UnsafeSearchResult FindClosestUnsafe(const SubmapLayers& L, const MapProcessingConfig& config,
                                     const Eigen::Vector2d& p_start, const Eigen::Vector2d& p_end) {
  UnsafeSearchResult r;
  if (L.size_x <= 0 || L.size_y <= 0 || !(L.resolution > 0.0) || L.known.empty()) return r;
  const double res = L.resolution;
  // grid coordinates (cells) of the segment
  const Eigen::Vector2d g0(p_start.x() / res - L.min_index_x, p_start.y() / res - L.min_index_y);
  const Eigen::Vector2d g1(p_end.x() / res - L.min_index_x, p_end.y() / res - L.min_index_y);
  if (!UsableGridPoint(g0) || !UsableGridPoint(g1)) return r;
  const double length = (p_end - p_start).norm();
  // the traversal runs on to p_end + kUnsafeRunExtensionM along the segment (only while
  // an unsafe run that started on the segment lasts): t in [0, t_end] on the segment
  const double extended = length + (length > 0.0 ? kUnsafeRunExtensionM : 0.0);
  const double t_end = length > 0.0 ? length / extended : 1.0;
  const Eigen::Vector2d g_far = length > 0.0 ? Eigen::Vector2d(g0 + (g1 - g0) / t_end) : g1;
  if (!UsableGridPoint(g_far)) return r;
  const Eigen::Vector2d dg = g_far - g0;
  const Eigen::Vector2d p_far = p_start + (p_end - p_start) / t_end;

  // exact traversal of the cells the segment passes (Amanatides and Woo)
  int i = static_cast<int>(std::floor(g0.x())), j = static_cast<int>(std::floor(g0.y()));
  const int i_end = static_cast<int>(std::floor(g_far.x())), j_end = static_cast<int>(std::floor(g_far.y()));
  const int step_i = dg.x() > 0 ? 1 : -1, step_j = dg.y() > 0 ? 1 : -1;
  constexpr double kInf = std::numeric_limits<double>::infinity();
  const double dt_i = dg.x() != 0.0 ? std::abs(1.0 / dg.x()) : kInf;
  const double dt_j = dg.y() != 0.0 ? std::abs(1.0 / dg.y()) : kInf;
  double t_i = dg.x() != 0.0 ? ((step_i > 0 ? (i + 1 - g0.x()) : (g0.x() - i)) * dt_i) : kInf;
  double t_j = dg.y() != 0.0 ? ((step_j > 0 ? (j + 1 - g0.y()) : (g0.y() - j)) * dt_j) : kInf;
  double t_enter = 0.0;  // segment parameter where the current cell is entered

  auto inside = [&](int a, int b) { return a >= 0 && b >= 0 && a < L.size_x && b < L.size_y; };
  auto at = [&](double t) -> Eigen::Vector2d { return p_start + t * (p_far - p_start); };
  bool in_run = false;
  float prev_height = kNaN;
  double best_jump = -1.0;
  const int max_cells = std::abs(i_end - i) + std::abs(j_end - j) + 1;
  for (int visited = 0; visited < max_cells; ++visited) {
    if (t_enter > t_end && !in_run) break;  // past the segment: only a run goes on
    if (!inside(i, j)) {
      r.left_submap = t_enter <= t_end;
      break;
    }
    bool unknown = false;
    const bool unsafe = IsUnsafe(L, config.unknown_is_unsafe, i, j, &unknown);
    const float h = L.elevation.at<float>(i, j);
    if (in_run) {
      // candidate edge at the boundary between the previous and this cell
      if (std::isfinite(h) && std::isfinite(prev_height) && std::abs(h - prev_height) > best_jump) {
        best_jump = std::abs(h - prev_height);
        r.p_odom_edge = at(t_enter);
        r.distance_to_edge_m = t_enter * extended;
        r.edge_height_change_m = h - prev_height;
      }
      if (!unsafe) break;  // the run ends at the first safe cell after it
    } else if (unsafe) {
      r.found = true;
      r.start_unsafe = visited == 0;
      r.p_odom_unsafe_cell = {(L.min_index_x + i + 0.5) * res, (L.min_index_y + j + 0.5) * res};
      r.p_odom_unsafe_entry = at(t_enter);
      r.distance_to_unsafe_m = t_enter * extended;
      r.p_odom_edge = r.p_odom_unsafe_entry;
      r.distance_to_edge_m = r.distance_to_unsafe_m;
      in_run = true;
      // the boundary into the first unsafe cell is an edge candidate too
      if (std::isfinite(h) && std::isfinite(prev_height)) {
        best_jump = std::abs(h - prev_height);
        r.edge_height_change_m = h - prev_height;
      }
    } else if (unknown) {
      r.crossed_unknown = true;
    }
    prev_height = h;
    // next cell
    if (t_i < t_j) {
      if (t_i > 1.0) break;
      t_enter = t_i;
      t_i += dt_i;
      i += step_i;
    } else {
      if (t_j > 1.0) break;
      t_enter = t_j;
      t_j += dt_j;
      j += step_j;
    }
  }
  return r;
}

}  // namespace stride::perception
