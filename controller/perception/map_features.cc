// Geometric features and foothold score of MapProcessor (map_processing.h): PCA normals
// (Sec 2.1.1), slope, curvature, roughness, step, uncertainty, score (eq 2.1) and its
// binary form (eq 2.2).
#include "perception/map_processing.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>

namespace stride::perception {
namespace {
constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();
// per-row accumulators of ComputeFeatures (see there)
constexpr int kRowSums = 22;
}  // namespace

void MapProcessor::ConfigureFeatures(const MapProcessingConfig& config, double res) {
  const SubmapLayers& L = layers_;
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
}

namespace {

// Four cells at a time (GCC / Clang vector extension: SSE on x86-64, NEON on arm64).
using Float4 = float __attribute__((vector_size(16)));
using Int4 = int __attribute__((vector_size(16)));  // lane masks of Float4 comparisons
inline Float4 Load4(const float* p) {
  Float4 v;
  std::memcpy(&v, p, sizeof v);
  return v;
}
inline void Store4(float* p, Float4 v) { std::memcpy(p, &v, sizeof v); }
inline Float4 Splat(float x) { return Float4{x, x, x, x}; }
inline Float4 Select(Int4 mask, Float4 a, Float4 b) { return mask ? a : b; }
inline Float4 Sqrt4(Float4 x) {
  Float4 r{};
  for (int k = 0; k < 4; ++k) r[k] = std::sqrt(x[k]);  // sqrtps
  return r;
}
inline Float4 Max4(Float4 a, Float4 b) { return a < b ? b : a; }

// asin(x) for |x| <= 0.5: x + x z P(z), z = x^2 (the minimax polynomial of Cephes'
// asinf, relative error below 3e-7)
inline Float4 AsinSmall(Float4 x) {
  const Float4 z = x * x;
  const Float4 poly = (((4.2163199048e-2f * z + 2.4181311049e-2f) * z + 4.5470025998e-2f) * z + 7.4953002686e-2f) * z +
                      1.6666752422e-1f;
  return x + x * z * poly;
}
constexpr float kHalfPi = static_cast<float>(M_PI / 2.0);
constexpr float kPi = static_cast<float>(M_PI);
// acos(y) for y in [-1, 1] and asin(x) for x in [0, 1], from AsinSmall: for |y| > 0.5
// acos(|y|) = 2 asin(sqrt((1 - |y|) / 2)) (accurate near 1, where acos is steep)
inline Float4 Acos4(Float4 y) {
  const Float4 a = y < 0.0f ? -y : y;
  const Float4 far = 2.0f * AsinSmall(Sqrt4(Max4(0.5f * (1.0f - a), Splat(0.0f))));
  const Float4 near = kHalfPi - AsinSmall(a);
  const Float4 r = Select(a > 0.5f, far, near);
  return Select(y < 0.0f, kPi - r, r);
}
inline Float4 Asin4(Float4 x) {
  const Float4 far = kHalfPi - 2.0f * AsinSmall(Sqrt4(Max4(0.5f * (1.0f - x), Splat(0.0f))));
  return Select(x > 0.5f, far, AsinSmall(x));
}
// cos(u) for u in [0, pi / 3]: Taylor series to u^10 (remainder below 4e-9)
inline Float4 CosSmall(Float4 u) {
  const Float4 z = u * u;
  return 1.0f + z * (-1.0f / 2 + z * (1.0f / 24 + z * (-1.0f / 720 + z * (1.0f / 40320 + z * (-1.0f / 3628800)))));
}

// Unit eigenvector of the eigenvalue x of the symmetric 3x3 matrix A (entries a00 ...
// a22): the largest cross product of two rows of A - x I (they span the plane
// orthogonal to it), n_z >= 0; Z where every cross product vanishes (A - x I has rank
// below 2: any direction of a repeated eigenvalue's plane is an eigenvector).
struct Vector4 {
  Float4 x, y, z;
};
inline Vector4 Eigenvector4(Float4 a00, Float4 a01, Float4 a02, Float4 a11, Float4 a12, Float4 a22, Float4 x) {
  const Float4 r00 = a00 - x, r11 = a11 - x, r22 = a22 - x;
  // u = row 0 x row 1, v = row 0 x row 2, w = row 1 x row 2
  const Float4 u0 = a01 * a12 - a02 * r11, u1 = a02 * a01 - r00 * a12, u2 = r00 * r11 - a01 * a01;
  const Float4 v0 = a01 * r22 - a02 * a12, v1 = a02 * a02 - r00 * r22, v2 = r00 * a12 - a01 * a02;
  const Float4 w0 = r11 * r22 - a12 * a12, w1 = a12 * a02 - a01 * r22, w2 = a01 * a12 - r11 * a02;
  const Float4 nu = u0 * u0 + u1 * u1 + u2 * u2, nv = v0 * v0 + v1 * v1 + v2 * v2, nw = w0 * w0 + w1 * w1 + w2 * w2;
  const Int4 u_best = (nu >= nv) & (nu >= nw), v_best = ~u_best & (nv >= nw);
  const Float4 ex = Select(u_best, u0, Select(v_best, v0, w0));
  const Float4 ey = Select(u_best, u1, Select(v_best, v1, w1));
  const Float4 ez = Select(u_best, u2, Select(v_best, v2, w2));
  const Float4 best = Select(u_best, nu, Select(v_best, nv, nw));
  const Int4 defined = best > 1e-30f;
  const Float4 scale = Select(ez < 0.0f, Splat(-1.0f), Splat(1.0f)) / Sqrt4(Select(defined, best, Splat(1.0f)));
  return {Select(defined, ex * scale, Splat(0.0f)), Select(defined, ey * scale, Splat(0.0f)),
          Select(defined, ez * scale, Splat(1.0f))};
}

// Per cell of four: the smallest eigenvalue of the symmetric positive semi-definite 3x3
// matrix C (a patch covariance, entries c00 ... c22) divided by its trace, and its unit
// eigenvector with n_z >= 0. With A = C / trace C (eigenvalues in [0, 1], sum 1), a first
// estimate x0 from the trigonometric solution of the characteristic cubic,
// A = I / 3 + p B with det B = 2 cos 3 phi: x0 = 1/3 + 2 p cos(phi + 2 pi / 3),
// phi = acos(det B / 2) / 3; its eigenvector v0 (Eigenvector4); then the Rayleigh
// quotient x1 = v0' A v0 (its error is second order in v0's, and it needs no
// cancellation-prone polynomial coefficients) and its eigenvector v1. Float arithmetic:
// lambda_0 / trace to about 1e-7, the eigenvector to about 1e-7 / ((lambda_1 -
// lambda_0) / trace) rad, except where the two smallest eigenvalues (almost) coincide
// (near_double_root; tests/perception/map_features_test.cc checks against Eigen's
// eigensolver).
struct Eigenpair4 {
  Float4 ratio;  // lambda_0 / trace (0 where the trace is not positive)
  Vector4 normal;
  // the two smallest eigenvalues (almost) coincide, det B / 2 > 1 - 5e-5: float costs
  // accuracy there (use SmallestEigenpair)
  Int4 near_double_root;
};
inline Eigenpair4 SmallestEigenpair4(Float4 c00, Float4 c01, Float4 c02, Float4 c11, Float4 c12, Float4 c22) {
  const Float4 trace = c00 + c11 + c22;
  const Int4 positive = trace > 0.0f;
  const Float4 inv = Select(positive, 1.0f / Select(positive, trace, Splat(1.0f)), Splat(0.0f));
  const Float4 a00 = c00 * inv, a01 = c01 * inv, a02 = c02 * inv, a11 = c11 * inv, a12 = c12 * inv, a22 = c22 * inv;
  constexpr float q = 1.0f / 3.0f;  // mean eigenvalue
  const Float4 b00 = a00 - q, b11 = a11 - q, b22 = a22 - q;
  const Float4 p2 = (b00 * b00 + b11 * b11 + b22 * b22 + 2.0f * (a01 * a01 + a02 * a02 + a12 * a12)) * (1.0f / 6.0f);
  const Int4 anisotropic = p2 > 1e-20f;
  const Float4 p2_safe = Select(anisotropic, p2, Splat(1.0f));
  const Float4 p = Sqrt4(p2_safe);
  const Float4 det_b = b00 * (b11 * b22 - a12 * a12) - a01 * (a01 * b22 - a12 * a02) + a02 * (a01 * a12 - b11 * a02);
  Float4 half_det = det_b / (2.0f * p2_safe * p);
  half_det = half_det < -1.0f ? Splat(-1.0f) : half_det;
  half_det = half_det > 1.0f ? Splat(1.0f) : half_det;
  // cos(phi + 2 pi / 3) = -cos(pi / 3 - phi), pi / 3 - phi in [0, pi / 3]
  const Float4 phi = Acos4(half_det) * (1.0f / 3.0f);
  const Float4 x0 = Select(anisotropic, q - 2.0f * p * CosSmall(static_cast<float>(M_PI / 3.0) - phi), Splat(q));
  const Vector4 v0 = Eigenvector4(a00, a01, a02, a11, a12, a22, x0);
  const Float4 x1 = v0.x * (a00 * v0.x + a01 * v0.y + a02 * v0.z) + v0.y * (a01 * v0.x + a11 * v0.y + a12 * v0.z) +
                    v0.z * (a02 * v0.x + a12 * v0.y + a22 * v0.z);
  return {Select(positive, Max4(x1, Splat(0.0f)), Splat(0.0f)), Eigenvector4(a00, a01, a02, a11, a12, a22, x1),
          anisotropic & (half_det > 1.0f - 5e-5f)};
}

// The same in double for one cell, for the patches whose two smallest eigenvalues
// (almost) coincide: there the float acos(det B / 2) near 1 would cost accuracy. The
// smallest eigenvalue of a symmetric positive semi-definite 3x3 matrix from Newton's
// method (thin patches) or the trigonometric solution refined by Newton steps, the
// eigenvector as in Eigenvector4. Returns false for a zero matrix.
bool SmallestEigenpair(const Eigen::Matrix3d& A_in, double* lambda, Eigen::Vector3d* v) {
  const double scale = A_in.trace();
  if (!(scale > 0.0)) return false;
  const Eigen::Matrix3d A = A_in * (1.0 / scale);  // eigenvalues in [0, 1], sum 1
  const double a00 = A(0, 0), a01 = A(0, 1), a02 = A(0, 2), a11 = A(1, 1), a12 = A(1, 2), a22 = A(2, 2);
  const double c1 = a00 * a11 - a01 * a01 + a00 * a22 - a02 * a02 + a11 * a22 - a12 * a12;
  const double c0 = a00 * (a11 * a22 - a12 * a12) - a01 * (a01 * a22 - a12 * a02) + a02 * (a01 * a12 - a11 * a02);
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
    const double p2 = (b00 * b00 + b11 * b11 + b22 * b22 + 2.0 * (a01 * a01 + a02 * a02 + a12 * a12)) / 6.0;
    x = q;  // isotropic: every direction is an eigenvector
    if (p2 > 1e-30) {
      const double p = std::sqrt(p2);
      const double det_b =
          b00 * (b11 * b22 - a12 * a12) - a01 * (a01 * b22 - a12 * a02) + a02 * (a01 * a12 - b11 * a02);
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

// One cell of the row arrays `rs` (row stride n, see ComputeFeatures) in double:
// normal, slope and curvature from the patch moments (SmallestEigenpair).
void SmallestEigenpairCell(float* rs, int n, int j) {
  const double inv_n = 1.0 / rs[0 * n + j];
  const double mx = rs[1 * n + j] * inv_n, my = rs[2 * n + j] * inv_n, mz = rs[3 * n + j] * inv_n;
  Eigen::Matrix3d cov;
  cov(0, 0) = rs[4 * n + j] * inv_n - mx * mx;
  cov(0, 1) = rs[5 * n + j] * inv_n - mx * my;
  cov(0, 2) = rs[7 * n + j] * inv_n - mx * mz;
  cov(1, 1) = rs[6 * n + j] * inv_n - my * my;
  cov(1, 2) = rs[8 * n + j] * inv_n - my * mz;
  cov(2, 2) = rs[9 * n + j] * inv_n - mz * mz;
  cov(1, 0) = cov(0, 1);
  cov(2, 0) = cov(0, 2);
  cov(2, 1) = cov(1, 2);
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();
  double lambda_min = 0.0;
  SmallestEigenpair(cov, &lambda_min, &normal);
  const double lambda_sum = std::max(cov.trace(), 0.0);
  if (normal.z() < 0.0) normal = -normal;
  rs[15 * n + j] = static_cast<float>(normal.x());
  rs[16 * n + j] = static_cast<float>(normal.y());
  rs[17 * n + j] = static_cast<float>(normal.z());
  const double horizontal = std::sqrt(normal.x() * normal.x() + normal.y() * normal.y());
  rs[20 * n + j] = static_cast<float>(horizontal < 0.5 ? std::asin(horizontal) : std::acos(normal.z()));
  rs[21 * n + j] = lambda_sum > 0.0 ? static_cast<float>(lambda_min / lambda_sum) : 0.0f;
}

// Patch loops of ComputeFeatures, four cells of a row at a time with the accumulators in
// registers. Unknown cells carry weight 0 and height 0, so the loops are branch-free.
// `rs` holds the per-row arrays (see kRowSums) with row stride `n`; j is the first of
// the four cells.

// any of the four 0 / 1 (or count) values from p on is positive
inline bool AnyKnown(const float* p) { return p[0] > 0.0f || p[1] > 0.0f || p[2] > 0.0f || p[3] > 0.0f; }

void AccumulateMoments(const std::vector<MapProcessor::PatchOffset>& patch, const float* h, const float* w, int j,
                       int n, float* rs) {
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

void AccumulateDeviation(const std::vector<MapProcessor::PatchOffset>& patch, const float* h, const float* w, int j,
                         int n, float* rs) {
  const Float4 zc = Load4(h + j);
  const Float4 mx = Load4(rs + 12 * n + j), my = Load4(rs + 13 * n + j), mz = Load4(rs + 14 * n + j);
  const Float4 nx = Load4(rs + 15 * n + j), ny = Load4(rs + 16 * n + j), nz = Load4(rs + 17 * n + j);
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
  const double penalty_per_unit[5] = {c.slope_weight / c.slope_critical_rad, c.curvature_weight / c.curvature_critical,
                                      c.roughness_weight / c.roughness_critical_m, c.step_weight / c.step_critical_m,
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
  float* __restrict__ slope_row = rs + 20 * n4;
  float* __restrict__ curv_row = rs + 21 * n4;
  for (int i = 0; i < L.size_x; ++i) {
    const auto* obs = L.observed.ptr<std::uint8_t>(i);
    const auto* var = L.variance.ptr<float>(i);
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
    // (blocks of four unknown cells have no patch: skipped, sn = 0)
    for (int j = 0; j < ny; j += 4) {
      if (AnyKnown(centre_weight + j)) {
        AccumulateMoments(patch_, centre, centre_weight, j, n4, rs);
      } else {
        Store4(sn + j, Splat(0.0f));
      }
    }
    // PCA per cell: normal = eigenvector of the smallest eigenvalue of the covariance
    for (int j = 0; j < ny; j += 4) {
      const Float4 n = Load4(sn + j);
      const Int4 ok = (Load4(centre_weight + j) > 0.0f) & (n >= min_cells);
      if (!AnyKnown(sn + j)) {
        Store4(cell_ok + j, Splat(0.0f));
        continue;
      }
      const Float4 inv_n = 1.0f / Select(ok, n, Splat(1.0f));
      const Float4 mx = Load4(sx + j) * inv_n, my = Load4(sy + j) * inv_n, mz = Load4(sz + j) * inv_n;
      const Eigenpair4 e = SmallestEigenpair4(Load4(sxx + j) * inv_n - mx * mx, Load4(sxy + j) * inv_n - mx * my,
                                              Load4(sxz + j) * inv_n - mx * mz, Load4(syy + j) * inv_n - my * my,
                                              Load4(syz + j) * inv_n - my * mz, Load4(szz + j) * inv_n - mz * mz);
      const Float4 zero = Splat(0.0f);
      Store4(cell_ok + j, Select(ok, Splat(1.0f), zero));
      Store4(mean_x + j, Select(ok, mx, zero));
      Store4(mean_y + j, Select(ok, my, zero));
      Store4(mean_z + j, Select(ok, mz, zero));
      Store4(norm_x + j, Select(ok, e.normal.x, zero));
      Store4(norm_y + j, Select(ok, e.normal.y, zero));
      Store4(norm_z + j, Select(ok, e.normal.z, zero));
      // acos(n_z), as asin of the horizontal part where acos is ill-conditioned (near 0)
      const Float4 horizontal = Sqrt4(e.normal.x * e.normal.x + e.normal.y * e.normal.y);
      Store4(slope_row + j, Select(horizontal < 0.5f, Asin4(horizontal), Acos4(e.normal.z)));
      Store4(curv_row + j, e.ratio);  // lambda_0 / (lambda_0 + lambda_1 + lambda_2)
      const Int4 redo = ok & e.near_double_root;
      for (int k = 0; k < 4 && j + k < ny; ++k) {
        if (redo[k]) SmallestEigenpairCell(rs, n4, j + k);
      }
    }
    // roughness: largest deviation from the patch plane along the normal
    for (int j = 0; j < ny; j += 4) {
      if (AnyKnown(cell_ok + j)) AccumulateDeviation(patch_, centre, centre_weight, j, n4, rs);
    }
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
      slope[j] = slope_row[j];
      curv[j] = curv_row[j];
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

}  // namespace stride::perception
