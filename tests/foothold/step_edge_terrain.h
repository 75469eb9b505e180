// Synthetic terrain for the foothold tests and bench: a straight step edge x = x_edge
// (world), height 0 before and `step_height_m` after it, with an unsafe band of
// half-width `band_half_width_m` around the edge (what the foothold score of eq 2.2
// marks unsafe next to a step).
//   StepEdgeTerrain: analytic segment/band intersection.
//   GridStepTerrain: the same terrain rasterised on a grid, searched cell by cell along
//                    the segment like perception::MapProcessor::FindClosestUnsafe (so the
//                    bench pays a realistic per-query cost).
#pragma once

#include <cmath>
#include <limits>
#include <vector>

#include "foothold/terrain_query.h"

namespace stride::foothold::testing {

// the step at x (exact heights, vertical normals away from the riser, unsafe in the band)
inline TerrainSample StepSample(double x, double x_edge, double half, double height) {
  TerrainSample t;
  t.known = t.observed = true;
  t.height_m = x < x_edge ? 0.0 : height;
  t.variance_m2 = 1e-6;
  t.safe = std::abs(x - x_edge) > half;
  t.score = t.safe ? 1.0 : 0.0;
  return t;
}

// highest point of the step within `radius` of the segment (the step fills every xy)
inline TerrainProfile StepProfile(const Eigen::Vector2d& a, const Eigen::Vector2d& b, double radius, double x_edge,
                                  double height) {
  TerrainProfile p;
  p.known = true;
  const double x_lo = std::min(a.x(), b.x()) - radius, x_hi = std::max(a.x(), b.x()) + radius;
  const bool low_side = x_lo < x_edge, high_side = x_hi >= x_edge;  // x < edge: 0, else height
  p.max_height_m = low_side && high_side ? std::max(0.0, height) : (high_side ? height : 0.0);
  const bool at_high = high_side && (!low_side || height > 0.0);
  p.p_world_max = at_high ? (a.x() > b.x() ? a : b) : (a.x() > b.x() ? b : a);
  return p;
}

class StepEdgeTerrain : public TerrainQuery {
 public:
  StepEdgeTerrain(double x_edge_m, double band_half_width_m, double step_height_m)
      : x_edge_(x_edge_m), half_(band_half_width_m), height_(step_height_m) {}

  TerrainSample Sample(const Eigen::Vector2d& p) const override { return StepSample(p.x(), x_edge_, half_, height_); }

  TerrainProfile MaxHeightAlong(const Eigen::Vector2d& p_start, const Eigen::Vector2d& p_end,
                                double radius) const override {
    return StepProfile(p_start, p_end, radius, x_edge_, height_);
  }

  UnsafeCellQuery ClosestUnsafe(const Eigen::Vector2d& p_start, const Eigen::Vector2d& p_end) const override {
    UnsafeCellQuery q;
    const double lo = x_edge_ - half_, hi = x_edge_ + half_;
    const double x0 = p_start.x(), x1 = p_end.x();
    if (std::max(x0, x1) < lo || std::min(x0, x1) > hi) return q;  // misses the band
    const double dx = x1 - x0;
    if (std::abs(dx) < 1e-12) {  // parallel to the edge, inside the band
      q.found = true;
      q.p_world_edge = {x_edge_, p_start.y()};
      q.distance_to_edge_m = std::abs(x0 - x_edge_);
      return q;
    }
    const double t = (x_edge_ - x0) / dx;  // edge on the segment's line (may lie past p_end)
    q.found = true;
    q.p_world_edge = p_start + t * (p_end - p_start);
    q.distance_to_edge_m = (q.p_world_edge - p_start).norm();
    q.edge_height_change_m = dx > 0 ? height_ : -height_;
    const double x_entry = dx > 0 ? std::max(lo, x0) : std::min(hi, x0);  // band entry along the segment
    q.p_world_unsafe_entry = p_start + (x_entry - x0) / dx * (p_end - p_start);
    return q;
  }

 private:
  double x_edge_, half_, height_;
};

class GridStepTerrain : public TerrainQuery {
 public:
  // Grid of `size` x `size` cells of `resolution_m`, centred on the world origin.
  GridStepTerrain(double x_edge_m, double band_half_width_m, double step_height_m, double resolution_m = 0.02,
                  int size = 150)
      : x_edge_(x_edge_m),
        half_(band_half_width_m),
        res_(resolution_m),
        size_(size),
        height_(step_height_m),
        unsafe_(static_cast<size_t>(size) * size) {
    for (int i = 0; i < size; ++i) {
      const double x = CellCentre(i);
      for (int j = 0; j < size; ++j) {
        unsafe_[static_cast<size_t>(i) * size + j] = std::abs(x - x_edge_m) <= band_half_width_m;
      }
    }
  }

  TerrainSample Sample(const Eigen::Vector2d& p) const override {
    const int i = Index(p.x()), j = Index(p.y());
    if (i < 0 || j < 0 || i >= size_ || j >= size_) return {};
    return StepSample(CellCentre(i), x_edge_, half_, height_);
  }

  TerrainProfile MaxHeightAlong(const Eigen::Vector2d& p_start, const Eigen::Vector2d& p_end,
                                double radius) const override {
    return StepProfile(p_start, p_end, radius, x_edge_, height_);
  }

  UnsafeCellQuery ClosestUnsafe(const Eigen::Vector2d& p_start, const Eigen::Vector2d& p_end) const override {
    UnsafeCellQuery q;
    const Eigen::Vector2d d = p_end - p_start;
    const double length = d.norm();
    const int steps = std::max(1, static_cast<int>(std::ceil(2.0 * length / res_)));
    for (int k = 0; k <= steps; ++k) {
      const Eigen::Vector2d p = p_start + (static_cast<double>(k) / steps) * d;
      const int i = Index(p.x()), j = Index(p.y());
      if (i < 0 || j < 0 || i >= size_ || j >= size_) return q;  // left the map
      if (!unsafe_[static_cast<size_t>(i) * size_ + j]) continue;
      // edge: where the segment's line crosses the step inside this unsafe run
      q.found = true;
      const double t = std::abs(d.x()) > 1e-12 ? (x_edge_ - p_start.x()) / d.x() : 0.0;
      q.p_world_edge = p_start + t * d;
      q.distance_to_edge_m = (q.p_world_edge - p_start).norm();
      q.edge_height_change_m = d.x() > 0 ? height_ : -height_;
      q.p_world_unsafe_entry = p;
      return q;
    }
    return q;
  }

 private:
  double CellCentre(int i) const { return (i - size_ / 2 + 0.5) * res_; }
  int Index(double x) const { return static_cast<int>(std::floor(x / res_)) + size_ / 2; }

  double x_edge_, half_, res_;
  int size_;
  double height_;
  std::vector<char> unsafe_;
};

// Stairs going up along +x: edges at x_first + k run (k = 0 .. count-1), the terrain
// k rise high between edge k-1 and k (0 before the first, count rise after the last),
// unsafe within band_half_width_m of an edge. Analytic, for segments along x.
class StairsTerrain : public TerrainQuery {
 public:
  StairsTerrain(double x_first_m, double rise_m, double run_m, int count, double band_half_width_m)
      : x0_(x_first_m), rise_(rise_m), run_(run_m), count_(count), half_(band_half_width_m) {}

  double Edge(int k) const { return x0_ + k * run_; }
  double Height(double x) const {
    int k = 0;
    while (k < count_ && x >= Edge(k)) ++k;
    return k * rise_;
  }

  TerrainSample Sample(const Eigen::Vector2d& p) const override {
    TerrainSample t;
    t.known = t.observed = true;
    t.height_m = Height(p.x());
    t.variance_m2 = 1e-6;
    t.safe = true;
    for (int k = 0; k < count_; ++k) t.safe = t.safe && std::abs(p.x() - Edge(k)) > half_;
    t.score = t.safe ? 1.0 : 0.0;
    return t;
  }

  TerrainProfile MaxHeightAlong(const Eigen::Vector2d& a, const Eigen::Vector2d& b, double radius) const override {
    TerrainProfile p;
    p.known = true;
    const double x_hi = std::max(a.x(), b.x()) + radius;
    p.max_height_m = Height(x_hi);
    p.p_world_max = a.x() > b.x() ? a : b;
    return p;
  }

  // the first band the segment meets (the band containing the start counts)
  UnsafeCellQuery ClosestUnsafe(const Eigen::Vector2d& p_start, const Eigen::Vector2d& p_end) const override {
    UnsafeCellQuery q;
    const double x0 = p_start.x(), x1 = p_end.x(), dx = x1 - x0;
    if (std::abs(dx) < 1e-12) return q;
    double best = std::numeric_limits<double>::infinity();
    for (int k = 0; k < count_; ++k) {
      const double lo = Edge(k) - half_, hi = Edge(k) + half_;
      if (std::max(x0, x1) < lo || std::min(x0, x1) > hi) continue;
      const double x_entry = dx > 0 ? std::max(lo, x0) : std::min(hi, x0);
      const double along = std::abs(x_entry - x0);
      if (along >= best) continue;
      best = along;
      q.found = true;
      q.p_world_unsafe_entry = p_start + (x_entry - x0) / dx * (p_end - p_start);
      q.p_world_edge = p_start + (Edge(k) - x0) / dx * (p_end - p_start);
      q.distance_to_edge_m = (q.p_world_edge - p_start).norm();
      q.edge_height_change_m = dx > 0 ? rise_ : -rise_;
    }
    return q;
  }

 private:
  double x0_, rise_, run_;
  int count_;
  double half_;
};

}  // namespace stride::foothold::testing
