// Hole filling of MapProcessor (map_processing.h): which holes are fillable, Telea's
// fast-marching inpainting, and the height spread that sets a filled cell's uncertainty.
#include "perception/map_processing.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace stride::perception {
namespace {
constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();
constexpr float kInfinity = std::numeric_limits<float>::infinity();
// hole-filling cell states
enum FillState : std::uint8_t { kKnown = 0, kBand = 1, kHole = 2, kBorder = 3 };
}  // namespace

void MapProcessor::ConfigureHoleFilling(const MapProcessingConfig& config, double res) {
  const SubmapLayers& L = layers_;
  const int cells = L.size_x * L.size_y;
  const double fill_px = config.max_fill_distance_m / res;
  fill_reach_ = static_cast<int>(std::floor(fill_px + 1e-9));
  max_fill_px2_ = fill_px * fill_px + 1e-9;
  spread_reach_ = static_cast<int>(std::ceil((config.max_fill_distance_m + config.inpaint_radius_m) / res));
  const double inpaint_px = config.inpaint_radius_m / res;
  const int inpaint_reach = static_cast<int>(std::floor(inpaint_px + 1e-9));
  fill_pad_ = inpaint_reach + 1;  // q +- 1 for the gradient at the farthest q
  fill_stride_ = L.size_y + 2 * fill_pad_;
  const size_t fill_cells = static_cast<size_t>(L.size_x + 2 * fill_pad_) * fill_stride_;
  fill_state_.assign(fill_cells, kBorder);
  fill_target_.assign(fill_cells, 0);
  fill_time_.assign(fill_cells, kInfinity);
  fill_height_.assign(fill_cells, 0.0f);
  fill_grad_i_.assign(fill_cells, 0.0f);
  fill_grad_j_.assign(fill_cells, 0.0f);
  column_distance_.assign(static_cast<size_t>(cells), 0);
  spread_lo_.assign(static_cast<size_t>(cells), 0.0f);
  spread_hi_.assign(static_cast<size_t>(cells), 0.0f);
  spread_row_.assign(static_cast<size_t>(L.size_y + 2 * spread_reach_) * 2, 0.0f);
  // every cell enters the heap at most once per known 4-neighbour
  heap_.clear();
  heap_.reserve(static_cast<size_t>(cells) * 4 + 16);
  fill_patch_.clear();
  for (int di = -inpaint_reach; di <= inpaint_reach; ++di) {
    for (int dj = -inpaint_reach; dj <= inpaint_reach; ++dj) {
      const int r2 = di * di + dj * dj;
      if (r2 == 0 || r2 > inpaint_px * inpaint_px + 1e-9) continue;
      fill_patch_.push_back({di * fill_stride_ + dj, static_cast<float>(di), static_cast<float>(dj),
                             static_cast<float>(1.0 / std::sqrt(r2)), 1.0f / static_cast<float>(r2)});
    }
  }
}

int MapProcessor::MarkFillableHoles() {
  const SubmapLayers& L = layers_;
  const int nx = L.size_x, ny = L.size_y, cap = fill_reach_ + 1;
  // exact Euclidean distance to the nearest observed cell, only where it is <= the fill
  // distance: rows to the nearest observed cell in each column (capped), then the
  // minimum of dj^2 + rows^2 over the columns within reach
  int* col = column_distance_.data();
  for (int i = 0; i < nx; ++i) {
    const auto* obs = L.observed.ptr<std::uint8_t>(i);
    int* d = col + i * ny;
    const int* above = i > 0 ? d - ny : nullptr;
    for (int j = 0; j < ny; ++j) {
      d[j] = obs[j] ? 0 : std::min(above ? above[j] + 1 : cap, cap);
    }
  }
  for (int i = nx - 2; i >= 0; --i) {
    int* d = col + i * ny;
    const int* below = d + ny;
    for (int j = 0; j < ny; ++j) d[j] = std::min(d[j], below[j] + 1);
  }
  int count = 0;
  for (int i = 0; i < nx; ++i) {
    const auto* obs = L.observed.ptr<std::uint8_t>(i);
    const int* d = col + i * ny;
    std::uint8_t* target = fill_target_.data() + (i + fill_pad_) * fill_stride_ + fill_pad_;
    for (int j = 0; j < ny; ++j) {
      target[j] = 0;
      if (obs[j]) continue;
      int best = std::numeric_limits<int>::max();
      const int lo = std::max(0, j - fill_reach_), hi = std::min(ny - 1, j + fill_reach_);
      for (int b = lo; b <= hi; ++b) {
        if (d[b] >= cap) continue;
        best = std::min(best, (b - j) * (b - j) + d[b] * d[b]);
      }
      if (best <= max_fill_px2_) {
        target[j] = 1;
        ++count;
      }
    }
  }
  return count;
}

float MapProcessor::ArrivalTime(int p) const {
  // first-order upwind solution of |grad T| = 1 from the known 4-neighbours
  auto known_time = [&](int q) { return fill_state_[q] == kKnown ? fill_time_[q] : kInfinity; };
  const float a = std::min(known_time(p - fill_stride_), known_time(p + fill_stride_));
  const float b = std::min(known_time(p - 1), known_time(p + 1));
  if (a == kInfinity && b == kInfinity) return kInfinity;
  if (std::abs(a - b) >= 1.0f) return std::min(a, b) + 1.0f;
  const float d = a - b;
  return 0.5f * (a + b + std::sqrt(2.0f - d * d));
}

void MapProcessor::UpdateHeightGradient(int q) {
  if (fill_state_[q] != kKnown) return;
  const std::uint8_t* state = fill_state_.data();
  const float* h = fill_height_.data();
  // one-sided or central difference over the known neighbours (0 if there are none)
  auto diff = [&](int step) -> float {
    const bool lo = state[q - step] == kKnown, hi = state[q + step] == kKnown;
    if (lo && hi) return 0.5f * (h[q + step] - h[q - step]);
    if (hi) return h[q + step] - h[q];
    if (lo) return h[q] - h[q - step];
    return 0.0f;
  };
  fill_grad_i_[q] = diff(fill_stride_);
  fill_grad_j_[q] = diff(1);
}

float MapProcessor::InpaintCell(int p) const {
  const std::uint8_t* state = fill_state_.data();
  const float* time = fill_time_.data();
  const float* h = fill_height_.data();
  const int S = fill_stride_;
  // one-sided or central difference over the known neighbours (0 if there are none)
  auto diff = [&](const float* v, int q, int step) -> float {
    const bool lo = state[q - step] == kKnown, hi = state[q + step] == kKnown;
    if (lo && hi) return 0.5f * (v[q + step] - v[q - step]);
    if (hi) return v[q + step] - v[q];
    if (lo) return v[q] - v[q - step];
    return 0.0f;
  };
  // fronts' normal at p: the gradient of the arrival time
  float ni = diff(time, p, S), nj = diff(time, p, 1);
  const float norm = std::sqrt(ni * ni + nj * nj);
  const bool has_normal = norm > 0.0f;
  if (has_normal) {
    ni /= norm;
    nj /= norm;
  }
  const float tp = time[p];
  float sum = 0.0f, weight = 0.0f;
  for (const FillOffset& o : fill_patch_) {
    const int q = p + o.delta;
    if (state[q] != kKnown) continue;
    // r = p - q
    const float ri = -o.di, rj = -o.dj;
    const float direction = has_normal ? std::max(std::abs(ri * ni + rj * nj) * o.inv_r, 1e-6f) : 1.0f;
    const float level = 1.0f / (1.0f + std::abs(tp - time[q]));
    const float w = direction * o.inv_r2 * level;
    const float estimate = h[q] + fill_grad_i_[q] * ri + fill_grad_j_[q] * rj;
    sum += w * estimate;
    weight += w;
  }
  return weight > 0.0f ? sum / weight : kNaN;
}

void MapProcessor::FillHoles() {
  SubmapLayers& L = layers_;
  const int nx = L.size_x, ny = L.size_y, S = fill_stride_;
  int remaining = MarkFillableHoles();
  if (remaining == 0) return;  // no hole is close enough to an observed cell

  // known = observed (T = 0), every hole starts far; border cells stay kBorder
  for (int i = 0; i < nx; ++i) {
    const auto* obs = L.observed.ptr<std::uint8_t>(i);
    const float* elev = L.elevation.ptr<float>(i);
    const int row = (i + fill_pad_) * S + fill_pad_;
    for (int j = 0; j < ny; ++j) {
      fill_state_[row + j] = obs[j] ? kKnown : kHole;
      fill_time_[row + j] = obs[j] ? 0.0f : kInfinity;
      fill_height_[row + j] = obs[j] ? elev[j] : 0.0f;
    }
  }
  // height gradients of the known cells (kept up to date as cells become known)
  for (int i = 0; i < nx; ++i) {
    const int row = (i + fill_pad_) * S + fill_pad_;
    for (int j = 0; j < ny; ++j) UpdateHeightGradient(row + j);
  }
  // narrow band: holes beside observed cells; a min-heap on T with lazy deletion (an
  // entry whose time no longer matches the cell's is stale)
  heap_.clear();
  auto later = [](const HeapEntry& a, const HeapEntry& b) { return a.time > b.time; };
  auto push = [&](int q, float t) {
    if (heap_.size() == heap_.capacity()) return;  // cannot happen: capacity is 4 x cells
    heap_.push_back({t, q});
    std::push_heap(heap_.begin(), heap_.end(), later);
  };
  for (int i = 0; i < nx; ++i) {
    const int row = (i + fill_pad_) * S + fill_pad_;
    for (int j = 0; j < ny; ++j) {
      const int p = row + j;
      if (fill_state_[p] != kHole) continue;
      const float t = ArrivalTime(p);
      if (t == kInfinity) continue;
      fill_state_[p] = kBand;
      fill_time_[p] = t;
      push(p, t);
    }
  }
  // march: fill every cell when its arrival time is final, from the cells known before it
  const float time_limit = static_cast<float>(2.0 * std::sqrt(max_fill_px2_) + 2.0);
  while (!heap_.empty() && remaining > 0) {
    std::pop_heap(heap_.begin(), heap_.end(), later);
    const HeapEntry e = heap_.back();
    heap_.pop_back();
    const int p = e.index;
    if (fill_state_[p] != kBand || e.time != fill_time_[p]) continue;
    if (e.time > time_limit) break;
    const float value = InpaintCell(p);
    if (std::isnan(value)) continue;
    fill_height_[p] = value;
    fill_state_[p] = kKnown;
    remaining -= fill_target_[p];
    for (const int q : {p, p - S, p + S, p - 1, p + 1}) UpdateHeightGradient(q);
    for (const int q : {p - S, p + S, p - 1, p + 1}) {
      if (fill_state_[q] != kHole && fill_state_[q] != kBand) continue;
      const float t = ArrivalTime(q);
      if (t < fill_time_[q]) {
        fill_state_[q] = kBand;
        fill_time_[q] = t;
        push(q, t);
      }
    }
  }

  // the height spread of the observed cells within spread_reach_ of a filled cell: a
  // hole next to a step could be at either height, so the filled cell is that
  // uncertain. Row-window min / max first, then over the rows of the window.
  const int R = spread_reach_;
  float* src_lo = spread_row_.data();
  float* src_hi = src_lo + (ny + 2 * R);
  constexpr float kInf = std::numeric_limits<float>::infinity();
  for (int i = 0; i < nx; ++i) {
    const auto* obs = L.observed.ptr<std::uint8_t>(i);
    const float* elev = L.elevation.ptr<float>(i);
    std::fill_n(src_lo, ny + 2 * R, kInf);
    std::fill_n(src_hi, ny + 2 * R, -kInf);
    for (int j = 0; j < ny; ++j) {
      src_lo[R + j] = obs[j] ? elev[j] : kInf;
      src_hi[R + j] = obs[j] ? elev[j] : -kInf;
    }
    float* lo = spread_lo_.data() + i * ny;
    float* hi = spread_hi_.data() + i * ny;
    std::copy_n(src_lo, ny, lo);
    std::copy_n(src_hi, ny, hi);
    for (int d = 1; d <= 2 * R; ++d) {
      for (int j = 0; j < ny; ++j) {
        lo[j] = std::min(lo[j], src_lo[j + d]);
        hi[j] = std::max(hi[j], src_hi[j + d]);
      }
    }
  }
  // write back only into the holes close enough to observed cells
  for (int i = 0; i < nx; ++i) {
    const int row = (i + fill_pad_) * S + fill_pad_;
    float* elev = L.elevation.ptr<float>(i);
    auto* known = L.known.ptr<std::uint8_t>(i);
    float* spread = fill_spread_.ptr<float>(i);
    for (int j = 0; j < ny; ++j) {
      const int p = row + j;
      if (!fill_target_[p] || fill_state_[p] != kKnown) continue;
      elev[j] = fill_height_[p];
      known[j] = 1;
      float lo = kInf, hi = -kInf;
      for (int a = std::max(0, i - R); a <= std::min(nx - 1, i + R); ++a) {
        lo = std::min(lo, spread_lo_[a * ny + j]);
        hi = std::max(hi, spread_hi_[a * ny + j]);
      }
      spread[j] = hi >= lo ? hi - lo : 0.0f;
    }
  }
}

}  // namespace stride::perception
