#include "perception/map_processing.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <opencv2/imgproc.hpp>
#include <stdexcept>
#include <string>

namespace stride::perception {
namespace {
constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();
constexpr float kInfinity = std::numeric_limits<float>::infinity();
// hole-filling cell states
enum FillState : std::uint8_t { kKnown = 0, kBand = 1, kHole = 2, kBorder = 3 };
// per-row accumulators of ComputeFeatures (see there)
constexpr int kRowSums = 20;
}  // namespace

void ValidateMapProcessingConfig(const MapProcessingConfig& c) {
  auto fail = [](const std::string& m) { throw std::invalid_argument("map_processing: " + m); };
  if (!(c.submap_length_x_m > 0.0 && c.submap_length_y_m > 0.0)) {
    fail("submap_length_x_m and submap_length_y_m must be > 0");
  }
  if (!(c.inpaint_radius_m > 0.0)) fail("inpaint_radius_m must be > 0");
  if (!(c.max_fill_distance_m >= 0.0)) fail("max_fill_distance_m must be >= 0");
  if (!(c.normal_radius_m > 0.0)) fail("normal_radius_m must be > 0 (0.05-0.1)");
  if (c.min_patch_cells < 3) fail("min_patch_cells must be >= 3 (a plane needs 3 points)");
  for (double crit : {c.slope_critical_rad, c.curvature_critical, c.roughness_critical_m,
                      c.step_critical_m, c.uncertainty_critical_m}) {
    if (!(crit > 0.0)) fail("every *_critical value must be > 0");
  }
  for (double w : {c.slope_weight, c.curvature_weight, c.roughness_weight, c.step_weight,
                   c.uncertainty_weight}) {
    if (!(w >= 0.0)) fail("every *_weight must be >= 0");
  }
  if (!(c.filled_uncertainty_m >= 0.0)) fail("filled_uncertainty_m must be >= 0");
  if (!(c.binary_threshold >= 0.0 && c.binary_threshold <= 1.0)) {
    fail("binary_threshold must be in [0, 1]");
  }
}

void MapProcessor::Configure(const MapProcessingConfig& config,
                             const ElevationMapConfig& map_config) {
  ValidateMapProcessingConfig(config);
  ValidateElevationMapConfig(map_config);
  config_ = config;
  const double res = map_config.resolution_m;
  const int map_nx = static_cast<int>(std::lround(map_config.length_x_m / res));
  const int map_ny = static_cast<int>(std::lround(map_config.length_y_m / res));
  SubmapLayers& L = layers_;
  L.resolution = res;
  L.size_x = std::min(map_nx, static_cast<int>(std::lround(config.submap_length_x_m / res)));
  L.size_y = std::min(map_ny, static_cast<int>(std::lround(config.submap_length_y_m / res)));
  const cv::Size size(L.size_y, L.size_x);  // cv::Size(cols, rows)
  L.observed.create(size, CV_8U);
  L.known.create(size, CV_8U);
  L.binary.create(size, CV_8U);
  for (cv::Mat* m : {&L.elevation, &L.normal_x, &L.normal_y, &L.normal_z, &L.slope,
                     &L.curvature, &L.roughness, &L.step, &L.uncertainty, &L.score,
                     &variance_, &horizontal_, &fill_spread_}) {
    m->create(size, CV_32F);
  }
  const int cells = L.size_x * L.size_y;

  // hole filling
  const double fill_px = config.max_fill_distance_m / res;
  fill_reach_ = static_cast<int>(std::floor(fill_px + 1e-9));
  max_fill_px2_ = fill_px * fill_px + 1e-9;
  spread_reach_ = static_cast<int>(
      std::ceil((config.max_fill_distance_m + config.inpaint_radius_m) / res));
  const double inpaint_px = config.inpaint_radius_m / res;
  const int inpaint_reach = static_cast<int>(std::floor(inpaint_px + 1e-9));
  fill_pad_ = inpaint_reach + 1;  // q +- 1 for the gradient at the farthest q
  fill_stride_ = L.size_y + 2 * fill_pad_;
  const size_t fill_cells = static_cast<size_t>(L.size_x + 2 * fill_pad_) * fill_stride_;
  fill_state_.assign(fill_cells, kBorder);
  fill_target_.assign(fill_cells, 0);
  fill_time_.assign(fill_cells, kInfinity);
  fill_height_.assign(fill_cells, 0.0f);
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

  // features
  pad_ = static_cast<int>(std::ceil(config.normal_radius_m / res));
  // four extra cells on the right: the patch loops run in blocks of four cells
  padded_stride_ = L.size_y + 2 * pad_ + 4;
  const int py = padded_stride_;
  padded_.assign(static_cast<size_t>(L.size_x + 2 * pad_) * py, 0.0f);
  padded_weight_.assign(padded_.size(), 0.0f);
  patch_.clear();
  const double r2 = config.normal_radius_m * config.normal_radius_m + 1e-12;
  for (int di = -pad_; di <= pad_; ++di) {
    for (int dj = -pad_; dj <= pad_; ++dj) {
      const double dx = di * res, dy = dj * res;
      if (dx * dx + dy * dy > r2) continue;
      patch_.push_back({di * py + dj, static_cast<float>(dx), static_cast<float>(dy)});
    }
  }
  row_stride_ = (L.size_y + 3) / 4 * 4;
  row_sums_.assign(static_cast<size_t>(kRowSums) * row_stride_, 0.0f);
  configured_ = true;
}

ProcessStatus MapProcessor::Process(const ElevationMap& map, const Eigen::Vector2d& p_odom_center) {
  ProcessStatus status;
  if (!configured_) return status;
  SubmapLayers& L = layers_;
  L.min_index_x = map.GlobalIndexX(p_odom_center.x()) - L.size_x / 2;
  L.min_index_y = map.GlobalIndexY(p_odom_center.y()) - L.size_y / 2;

  // submap extraction
  for (int i = 0; i < L.size_x; ++i) {
    const int kx = L.min_index_x + i;
    auto* obs = L.observed.ptr<std::uint8_t>(i);
    auto* elev = L.elevation.ptr<float>(i);
    auto* var = variance_.ptr<float>(i);
    auto* hor = horizontal_.ptr<float>(i);
    for (int j = 0; j < L.size_y; ++j) {
      const int ky = L.min_index_y + j;
      const bool valid = map.InWindow(kx, ky) && map.IsValid(kx, ky);
      obs[j] = valid ? 1 : 0;
      elev[j] = valid ? map.Height(kx, ky) : kNaN;
      var[j] = valid ? map.Variance(kx, ky) : 0.0f;
      hor[j] = valid ? map.HorizontalVariance(kx, ky) : 0.0f;
      status.observed += valid;
    }
  }
  L.observed.copyTo(L.known);  // same size and type: no allocation
  if (config_.fill_holes && status.observed > 0 && status.observed < L.size_x * L.size_y) {
    FillHoles();
  }
  ComputeFeatures(static_cast<float>(map.config().bound_sigma));

  for (int i = 0; i < L.size_x; ++i) {
    const auto* known = L.known.ptr<std::uint8_t>(i);
    const auto* bin = L.binary.ptr<std::uint8_t>(i);
    for (int j = 0; j < L.size_y; ++j) {
      status.known += known[j];
      status.safe += bin[j];
    }
  }
  status.filled = status.known - status.observed;
  return status;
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
    const float direction =
        has_normal ? std::max(std::abs(ri * ni + rj * nj) * o.inv_r, 1e-6f) : 1.0f;
    const float level = 1.0f / (1.0f + std::abs(tp - time[q]));
    const float w = direction * o.inv_r2 * level;
    const float estimate = h[q] + diff(h, q, S) * ri + diff(h, q, 1) * rj;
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

namespace {

// Smallest eigenvalue and its unit eigenvector of a symmetric positive semi-definite 3x3
// matrix (a patch covariance): the eigenvalue from the trigonometric solution of the
// characteristic cubic (one acos and one cos, A = q I + p B with det B = 2 cos 3 phi),
// the eigenvector as the largest cross product of two rows of A - lambda I (they span
// the plane orthogonal to it). Cheaper than a full eigendecomposition and robust for
// (near) repeated eigenvalues. Returns false for a zero matrix.
bool SmallestEigenpair(const Eigen::Matrix3d& A_in, double* lambda, Eigen::Vector3d* v) {
  const double scale = A_in.trace();
  if (!(scale > 0.0)) return false;
  const Eigen::Matrix3d A = A_in * (1.0 / scale);  // eigenvalues in [0, 1], sum 1
  const double a00 = A(0, 0), a01 = A(0, 1), a02 = A(0, 2), a11 = A(1, 1), a12 = A(1, 2),
               a22 = A(2, 2);
  const double c1 = a00 * a11 - a01 * a01 + a00 * a22 - a02 * a02 + a11 * a22 - a12 * a12;
  const double c0 = a00 * (a11 * a22 - a12 * a12) - a01 * (a01 * a22 - a12 * a02) +
                    a02 * (a01 * a12 - a11 * a02);
  // characteristic polynomial p(x) = x^3 - x^2 + c1 x - c0 (trace 1) and p'(x)
  auto newton_step = [&](double x) {
    const double poly = ((x - 1.0) * x + c1) * x - c0;
    const double slope = (3.0 * x - 2.0) * x + c1;
    return slope > 1e-6 ? poly / slope : std::numeric_limits<double>::quiet_NaN();
  };
  // a patch of a surface has lambda_0 << lambda_1: Newton's method from 0 (left of the
  // smallest root, where p rises and is concave, so the iterates increase monotonically
  // to it) converges in a few steps
  double x = 0.0;
  bool converged = false;
  if (c0 >= 0.0) {
    for (int it = 0; it < 4 && !converged; ++it) {
      const double step = newton_step(x);
      if (!std::isfinite(step)) break;
      x -= step;
      converged = std::abs(step) <= 1e-13;
      if (x > 0.01) break;  // not a thin patch (noise or an edge): slow here, use the trig
    }
  }
  if (!converged) {
    // otherwise the trigonometric solution (A = q I + p B with det B = 2 cos 3 phi)
    constexpr double q = 1.0 / 3.0;  // mean eigenvalue
    const double b00 = a00 - q, b11 = a11 - q, b22 = a22 - q;
    const double p2 =
        (b00 * b00 + b11 * b11 + b22 * b22 + 2.0 * (a01 * a01 + a02 * a02 + a12 * a12)) / 6.0;
    x = q;  // isotropic: every direction is an eigenvector
    if (p2 > 1e-30) {
      const double p = std::sqrt(p2);
      const double det_b = b00 * (b11 * b22 - a12 * a12) - a01 * (a01 * b22 - a12 * a02) +
                           a02 * (a01 * a12 - b11 * a02);
      const double half_det = std::clamp(det_b / (2.0 * p2 * p), -1.0, 1.0);
      // the trigonometry in float (several times cheaper), then Newton steps restore
      // double precision where the root is simple
      const double phi = std::acos(static_cast<float>(half_det)) / 3.0;
      x = q + 2.0 * p * std::cos(static_cast<float>(phi + 2.0 * M_PI / 3.0));
      for (int it = 0; it < 2; ++it) {
        const double step = newton_step(x);
        if (!(std::abs(step) < 1e-5)) break;  // NaN at a (near) double root
        x -= step;
      }
    }
  }
  const Eigen::Vector3d r0(a00 - x, a01, a02), r1(a01, a11 - x, a12), r2(a02, a12, a22 - x);
  const Eigen::Vector3d c01 = r0.cross(r1), c02 = r0.cross(r2), c12 = r1.cross(r2);
  const double n01 = c01.squaredNorm(), n02 = c02.squaredNorm(), n12 = c12.squaredNorm();
  const Eigen::Vector3d& best = n01 >= n02 ? (n01 >= n12 ? c01 : c12) : (n02 >= n12 ? c02 : c12);
  const double best_norm2 = std::max({n01, n02, n12});
  // all cross products vanish only for a (near) isotropic matrix: any direction is an
  // eigenvector
  *v = best_norm2 > 1e-300 ? Eigen::Vector3d(best / std::sqrt(best_norm2)) : Eigen::Vector3d::UnitZ();
  *lambda = std::max(x, 0.0) * scale;
  return true;
}

// Patch loops of ComputeFeatures, four cells of a row at a time with the accumulators in
// registers (GCC / Clang vector extension). Unknown cells carry weight 0 and height 0,
// so the loops are branch-free. `rs` holds the per-row arrays (see kRowSums) with row
// stride `n`; j is the first of the four cells.
using Float4 = float __attribute__((vector_size(16)));
inline Float4 Load4(const float* p) {
  Float4 v;
  std::memcpy(&v, p, sizeof v);
  return v;
}
inline void Store4(float* p, Float4 v) { std::memcpy(p, &v, sizeof v); }

void AccumulateMoments(const std::vector<MapProcessor::PatchOffset>& patch, const float* h,
                       const float* w, int j, int n, float* rs) {
  const Float4 zc = Load4(h + j);
  Float4 sn{}, sx{}, sy{}, sz{}, sxx{}, sxy{}, syy{}, sxz{}, syz{}, szz{}, zmin{}, zmax{};
  for (const auto& o : patch) {
    const Float4 m = Load4(w + o.delta + j);
    const Float4 dz = m * (Load4(h + o.delta + j) - zc);
    const float dx = o.dx, dy = o.dy;
    sn += m;
    sx += m * dx;
    sy += m * dy;
    sz += dz;
    sxx += m * (dx * dx);
    sxy += m * (dx * dy);
    syy += m * (dy * dy);
    sxz += dx * dz;
    syz += dy * dz;
    szz += dz * dz;
    zmin = dz < zmin ? dz : zmin;
    zmax = zmax < dz ? dz : zmax;
  }
  const Float4* sums[] = {&sn, &sx, &sy, &sz, &sxx, &sxy, &syy, &sxz, &syz, &szz, &zmin, &zmax};
  for (int k = 0; k < 12; ++k) Store4(rs + k * n + j, *sums[k]);
}

void AccumulateDeviation(const std::vector<MapProcessor::PatchOffset>& patch, const float* h,
                         const float* w, int j, int n, float* rs) {
  const Float4 zc = Load4(h + j);
  const Float4 mx = Load4(rs + 12 * n + j), my = Load4(rs + 13 * n + j),
               mz = Load4(rs + 14 * n + j);
  const Float4 nx = Load4(rs + 15 * n + j), ny = Load4(rs + 16 * n + j),
               nz = Load4(rs + 17 * n + j);
  Float4 dev_max{};
  for (const auto& o : patch) {
    Float4 dev = (o.dx - mx) * nx + (o.dy - my) * ny + (Load4(h + o.delta + j) - zc - mz) * nz;
    dev = dev < 0.0f ? -dev : dev;
    dev *= Load4(w + o.delta + j);
    dev_max = dev_max < dev ? dev : dev_max;
  }
  Store4(rs + 18 * n + j, dev_max);
}

}  // namespace

void MapProcessor::ComputeFeatures(float bound_sigma) {
  SubmapLayers& L = layers_;
  const int ny = L.size_y;
  const int py = padded_stride_, n4 = row_stride_;
  // heights and a 0 / 1 weight: the patch loops below are branch-free (vectorised)
  for (int i = 0; i < L.size_x; ++i) {
    const float* elev = L.elevation.ptr<float>(i);
    const auto* known = L.known.ptr<std::uint8_t>(i);
    float* h = padded_.data() + (i + pad_) * py + pad_;
    float* w = padded_weight_.data() + (i + pad_) * py + pad_;
    for (int j = 0; j < ny; ++j) {
      h[j] = known[j] ? elev[j] : 0.0f;
      w[j] = known[j] ? 1.0f : 0.0f;
    }
  }
  const MapProcessingConfig& c = config_;
  const float min_cells = static_cast<float>(c.min_patch_cells);
  // eq 2.1 per measure: w_i / v_crit_i
  const double penalty_per_unit[5] = {c.slope_weight / c.slope_critical_rad,
                                      c.curvature_weight / c.curvature_critical,
                                      c.roughness_weight / c.roughness_critical_m,
                                      c.step_weight / c.step_critical_m,
                                      c.uncertainty_weight / c.uncertainty_critical_m};
  // per-row accumulators, one array of size_y each, so the patch loops run along a row
  float* const rs = row_sums_.data();
  float* __restrict__ sn = rs + 0 * n4;
  float* __restrict__ sx = rs + 1 * n4;
  float* __restrict__ sy = rs + 2 * n4;
  float* __restrict__ sz = rs + 3 * n4;
  float* __restrict__ sxx = rs + 4 * n4;
  float* __restrict__ sxy = rs + 5 * n4;
  float* __restrict__ syy = rs + 6 * n4;
  float* __restrict__ sxz = rs + 7 * n4;
  float* __restrict__ syz = rs + 8 * n4;
  float* __restrict__ szz = rs + 9 * n4;
  float* __restrict__ zmin = rs + 10 * n4;
  float* __restrict__ zmax = rs + 11 * n4;
  // after the PCA, the same storage holds the patch mean and normal per cell
  float* __restrict__ mean_x = rs + 12 * n4;
  float* __restrict__ mean_y = rs + 13 * n4;
  float* __restrict__ mean_z = rs + 14 * n4;
  float* __restrict__ norm_x = rs + 15 * n4;
  float* __restrict__ norm_y = rs + 16 * n4;
  float* __restrict__ norm_z = rs + 17 * n4;
  float* __restrict__ dev_max = rs + 18 * n4;
  float* __restrict__ cell_ok = rs + 19 * n4;  // 1: the cell has a patch
  for (int i = 0; i < L.size_x; ++i) {
    const auto* known = L.known.ptr<std::uint8_t>(i);
    const auto* obs = L.observed.ptr<std::uint8_t>(i);
    const auto* var = variance_.ptr<float>(i);
    const auto* hor = horizontal_.ptr<float>(i);
    float* nx = L.normal_x.ptr<float>(i);
    float* nyl = L.normal_y.ptr<float>(i);
    float* nz = L.normal_z.ptr<float>(i);
    float* slope = L.slope.ptr<float>(i);
    float* curv = L.curvature.ptr<float>(i);
    float* rough = L.roughness.ptr<float>(i);
    float* step = L.step.ptr<float>(i);
    float* unc = L.uncertainty.ptr<float>(i);
    float* score = L.score.ptr<float>(i);
    auto* bin = L.binary.ptr<std::uint8_t>(i);
    const float* __restrict__ centre = padded_.data() + (i + pad_) * py + pad_;
    const float* __restrict__ centre_weight = padded_weight_.data() + (i + pad_) * py + pad_;
    const float* spread = fill_spread_.ptr<float>(i);

    // patch moments of the known cells, heights relative to the centre cell
    for (int j = 0; j < ny; j += 4) AccumulateMoments(patch_, centre, centre_weight, j, n4, rs);
    // PCA per cell: normal = eigenvector of the smallest eigenvalue of the covariance
    for (int j = 0; j < ny; ++j) {
      if (!known[j] || !(sn[j] >= min_cells)) {
        cell_ok[j] = 0.0f;
        mean_x[j] = mean_y[j] = mean_z[j] = norm_x[j] = norm_y[j] = norm_z[j] = 0.0f;
        continue;
      }
      cell_ok[j] = 1.0f;
      const double inv_n = 1.0 / sn[j];
      const double mx = sx[j] * inv_n, my = sy[j] * inv_n, mz = sz[j] * inv_n;
      Eigen::Matrix3d cov;
      cov(0, 0) = sxx[j] * inv_n - mx * mx;
      cov(0, 1) = sxy[j] * inv_n - mx * my;
      cov(0, 2) = sxz[j] * inv_n - mx * mz;
      cov(1, 1) = syy[j] * inv_n - my * my;
      cov(1, 2) = syz[j] * inv_n - my * mz;
      cov(2, 2) = szz[j] * inv_n - mz * mz;
      cov(1, 0) = cov(0, 1);
      cov(2, 0) = cov(0, 2);
      cov(2, 1) = cov(1, 2);
      Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();
      double lambda_min = 0.0;
      SmallestEigenpair(cov, &lambda_min, &normal);
      const double lambda_sum = std::max(cov.trace(), 0.0);  // sum of the eigenvalues
      if (normal.z() < 0.0) normal = -normal;
      mean_x[j] = static_cast<float>(mx);
      mean_y[j] = static_cast<float>(my);
      mean_z[j] = static_cast<float>(mz);
      norm_x[j] = static_cast<float>(normal.x());
      norm_y[j] = static_cast<float>(normal.y());
      norm_z[j] = static_cast<float>(normal.z());
      // acos(n_z) in float (cheaper), as asin of the horizontal part where acos is
      // ill-conditioned (near 0)
      const float horizontal = static_cast<float>(std::sqrt(normal.x() * normal.x() + normal.y() * normal.y()));
      slope[j] = horizontal < 0.5f ? std::asin(horizontal) : std::acos(static_cast<float>(normal.z()));
      curv[j] = lambda_sum > 0.0 ? static_cast<float>(lambda_min / lambda_sum) : 0.0f;
    }
    // roughness: largest deviation from the patch plane along the normal
    for (int j = 0; j < ny; j += 4) AccumulateDeviation(patch_, centre, centre_weight, j, n4, rs);
    for (int j = 0; j < ny; ++j) {
      if (cell_ok[j] == 0.0f) {
        nx[j] = nyl[j] = nz[j] = slope[j] = curv[j] = rough[j] = step[j] = unc[j] = kNaN;
        score[j] = 0.0f;
        bin[j] = 0;
        continue;
      }
      nx[j] = norm_x[j];
      nyl[j] = norm_y[j];
      nz[j] = norm_z[j];
      rough[j] = dev_max[j];
      step[j] = zmax[j] - zmin[j];
      if (obs[j]) {
        const double n_x = norm_x[j], n_y = norm_y[j], n_z = norm_z[j];
        const double grad2 = (n_x * n_x + n_y * n_y) / std::max(n_z * n_z, 1e-6);
        unc[j] = 2.0f * bound_sigma * static_cast<float>(std::sqrt(var[j] + grad2 * hor[j]));
      } else {
        unc[j] = static_cast<float>(c.filled_uncertainty_m) + spread[j];
      }
      // eq 2.1 and eq 2.2
      const double penalty = penalty_per_unit[0] * slope[j] + penalty_per_unit[1] * curv[j] +
                             penalty_per_unit[2] * rough[j] + penalty_per_unit[3] * step[j] +
                             penalty_per_unit[4] * unc[j];
      score[j] = static_cast<float>(std::max(1.0 - penalty, 0.0));
      bin[j] = score[j] >= c.binary_threshold ? 1 : 0;
    }
  }
}

float MapProcessor::Sample(const cv::Mat& layer, const Eigen::Vector2d& p) const {
  const SubmapLayers& L = layers_;
  const int i = static_cast<int>(std::floor(p.x() / L.resolution)) - L.min_index_x;
  const int j = static_cast<int>(std::floor(p.y() / L.resolution)) - L.min_index_y;
  if (i < 0 || j < 0 || i >= L.size_x || j >= L.size_y) return kNaN;
  if (layer.type() == CV_8U) return layer.at<std::uint8_t>(i, j);
  return layer.at<float>(i, j);
}

bool MapProcessor::IsUnsafe(int i, int j, bool* unknown) const {
  *unknown = layers_.known.at<std::uint8_t>(i, j) == 0;
  if (*unknown) return config_.unknown_is_unsafe;
  return layers_.binary.at<std::uint8_t>(i, j) == 0;
}

UnsafeSearchResult MapProcessor::FindClosestUnsafe(const Eigen::Vector2d& p_start,
                                                   const Eigen::Vector2d& p_end) const {
  UnsafeSearchResult r;
  if (!configured_) return r;
  const SubmapLayers& L = layers_;
  const double res = L.resolution;
  // grid coordinates (cells) of the segment
  const Eigen::Vector2d g0(p_start.x() / res - L.min_index_x, p_start.y() / res - L.min_index_y);
  const Eigen::Vector2d g1(p_end.x() / res - L.min_index_x, p_end.y() / res - L.min_index_y);
  const Eigen::Vector2d dg = g1 - g0;
  const double length = (p_end - p_start).norm();

  // exact traversal of the cells the segment passes (Amanatides and Woo)
  int i = static_cast<int>(std::floor(g0.x())), j = static_cast<int>(std::floor(g0.y()));
  const int i_end = static_cast<int>(std::floor(g1.x())), j_end = static_cast<int>(std::floor(g1.y()));
  const int step_i = dg.x() > 0 ? 1 : -1, step_j = dg.y() > 0 ? 1 : -1;
  constexpr double kInf = std::numeric_limits<double>::infinity();
  const double dt_i = dg.x() != 0.0 ? std::abs(1.0 / dg.x()) : kInf;
  const double dt_j = dg.y() != 0.0 ? std::abs(1.0 / dg.y()) : kInf;
  double t_i = dg.x() != 0.0 ? ((step_i > 0 ? (i + 1 - g0.x()) : (g0.x() - i)) * dt_i) : kInf;
  double t_j = dg.y() != 0.0 ? ((step_j > 0 ? (j + 1 - g0.y()) : (g0.y() - j)) * dt_j) : kInf;
  double t_enter = 0.0;  // segment parameter where the current cell is entered

  auto inside = [&](int a, int b) { return a >= 0 && b >= 0 && a < L.size_x && b < L.size_y; };
  auto at = [&](double t) -> Eigen::Vector2d { return p_start + t * (p_end - p_start); };
  bool in_run = false;
  float prev_height = kNaN;
  double best_jump = -1.0;
  const int max_cells = std::abs(i_end - i) + std::abs(j_end - j) + 1;
  for (int visited = 0; visited < max_cells; ++visited) {
    if (!inside(i, j)) {
      r.left_submap = true;
      break;
    }
    bool unknown = false;
    const bool unsafe = IsUnsafe(i, j, &unknown);
    const float h = L.elevation.at<float>(i, j);
    if (in_run) {
      // candidate edge at the boundary between the previous and this cell
      if (std::isfinite(h) && std::isfinite(prev_height) &&
          std::abs(h - prev_height) > best_jump) {
        best_jump = std::abs(h - prev_height);
        r.p_odom_edge = at(t_enter);
        r.distance_to_edge_m = t_enter * length;
        r.edge_height_change_m = h - prev_height;
      }
      if (!unsafe) break;  // the run ends at the first safe cell after it
    } else if (unsafe) {
      r.found = true;
      r.start_unsafe = visited == 0;
      r.p_odom_unsafe_cell = {(L.min_index_x + i + 0.5) * res, (L.min_index_y + j + 0.5) * res};
      r.p_odom_unsafe_entry = at(t_enter);
      r.distance_to_unsafe_m = t_enter * length;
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
