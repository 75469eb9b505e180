#include "perception/map_processing.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <limits>
#include <opencv2/imgproc.hpp>
#include <opencv2/photo.hpp>
#include <stdexcept>
#include <string>

namespace stride::perception {
namespace {
constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();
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
                     &variance_, &horizontal_, &hole_distance_, &inpaint_src_, &inpainted_, &fill_spread_}) {
    m->create(size, CV_32F);
  }
  hole_mask_.create(size, CV_8U);
  fillable_.create(size, CV_8U);

  pad_ = static_cast<int>(std::ceil(config.normal_radius_m / res));
  const int py = L.size_y + 2 * pad_;
  padded_.assign(static_cast<size_t>(L.size_x + 2 * pad_) * py, kNaN);
  patch_.clear();
  const double r2 = config.normal_radius_m * config.normal_radius_m + 1e-12;
  for (int di = -pad_; di <= pad_; ++di) {
    for (int dj = -pad_; dj <= pad_; ++dj) {
      const double dx = di * res, dy = dj * res;
      if (dx * dx + dy * dy > r2) continue;
      patch_.push_back({di * py + dj, static_cast<float>(dx), static_cast<float>(dy)});
    }
  }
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
  L.observed.copyTo(L.known);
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

void MapProcessor::FillHoles() {
  SubmapLayers& L = layers_;
  // holes: 255, observed: 0; distance of every hole to the nearest observed cell
  cv::compare(L.observed, 0, hole_mask_, cv::CMP_EQ);
  cv::distanceTransform(hole_mask_, hole_distance_, cv::DIST_L2, cv::DIST_MASK_PRECISE);
  // inpaint in float. OpenCV's Telea implementation returns garbage for float images
  // whose values vary by centimetres around 1 (measured: errors of metres), so the
  // heights are inpainted in millimetres relative to the mean observed height and
  // converted back; hole values are set to 0 (Telea does not read them).
  const double mean_height = cv::mean(L.elevation, L.observed)[0];
  L.elevation.convertTo(inpaint_src_, CV_32F, 1000.0, -1000.0 * mean_height);
  inpaint_src_.setTo(0.0f, hole_mask_);
  const float max_fill = static_cast<float>(config_.max_fill_distance_m / L.resolution);
  cv::compare(hole_distance_, max_fill, fillable_, cv::CMP_LE);
  cv::bitwise_and(fillable_, hole_mask_, fillable_);
  // cv::inpaint's cost grows with the image it is given: run it only on the bounding box
  // of the holes that will be written back, grown by the inpainting radius; every hole
  // inside the box stays masked, so unfillable holes are never used as sources
  const cv::Rect box = cv::boundingRect(fillable_);
  if (box.area() == 0) return;
  const int grow = static_cast<int>(std::ceil(config_.inpaint_radius_m / L.resolution)) + 2;
  const cv::Rect roi = (box + cv::Size(2 * grow, 2 * grow) - cv::Point(grow, grow)) &
                       cv::Rect(0, 0, L.size_y, L.size_x);
  const double radius_px = config_.inpaint_radius_m / L.resolution;
  inpainted_.setTo(std::numeric_limits<float>::quiet_NaN());
  cv::Mat inpainted_roi = inpainted_(roi);  // a view: inpaint writes into inpainted_
  cv::inpaint(inpaint_src_(roi), hole_mask_(roi), inpainted_roi, radius_px, cv::INPAINT_TELEA);
  inpainted_roi.convertTo(inpainted_roi, CV_32F, 1e-3, mean_height);
  // write back only into holes close enough to observed cells
  const float max_fill_px = static_cast<float>(config_.max_fill_distance_m / L.resolution);
  const int reach = static_cast<int>(std::ceil((config_.max_fill_distance_m + config_.inpaint_radius_m) /
                                               L.resolution));
  for (int i = 0; i < L.size_x; ++i) {
    const auto* hole = hole_mask_.ptr<std::uint8_t>(i);
    const auto* dist = hole_distance_.ptr<float>(i);
    const auto* fill = inpainted_.ptr<float>(i);
    auto* elev = L.elevation.ptr<float>(i);
    auto* known = L.known.ptr<std::uint8_t>(i);
    for (int j = 0; j < L.size_y; ++j) {
      if (hole[j] && dist[j] <= max_fill_px && std::isfinite(fill[j])) {
        elev[j] = fill[j];
        known[j] = 1;
        // the height spread of the observed cells the fill drew from: a hole next to
        // a step could be at either height, so the filled cell is that uncertain
        float lo = std::numeric_limits<float>::infinity(), hi = -lo;
        for (int a = std::max(0, i - reach); a <= std::min(L.size_x - 1, i + reach); ++a) {
          const auto* obs = L.observed.ptr<std::uint8_t>(a);
          const float* h = L.elevation.ptr<float>(a);
          for (int b = std::max(0, j - reach); b <= std::min(L.size_y - 1, j + reach); ++b) {
            if (!obs[b]) continue;
            lo = std::min(lo, h[b]);
            hi = std::max(hi, h[b]);
          }
        }
        fill_spread_.at<float>(i, j) = hi >= lo ? hi - lo : 0.0f;
      }
    }
  }
}

void MapProcessor::ComputeFeatures(float bound_sigma) {
  SubmapLayers& L = layers_;
  const int py = L.size_y + 2 * pad_;
  for (int i = 0; i < L.size_x; ++i) {
    std::copy_n(L.elevation.ptr<float>(i), L.size_y, padded_.data() + (i + pad_) * py + pad_);
  }
  const MapProcessingConfig& c = config_;
  const int min_cells = c.min_patch_cells;
  for (int i = 0; i < L.size_x; ++i) {
    const auto* known = L.known.ptr<std::uint8_t>(i);
    const auto* obs = L.observed.ptr<std::uint8_t>(i);
    const auto* var = variance_.ptr<float>(i);
    const auto* hor = horizontal_.ptr<float>(i);
    float* nx = L.normal_x.ptr<float>(i);
    float* ny = L.normal_y.ptr<float>(i);
    float* nz = L.normal_z.ptr<float>(i);
    float* slope = L.slope.ptr<float>(i);
    float* curv = L.curvature.ptr<float>(i);
    float* rough = L.roughness.ptr<float>(i);
    float* step = L.step.ptr<float>(i);
    float* unc = L.uncertainty.ptr<float>(i);
    float* score = L.score.ptr<float>(i);
    auto* bin = L.binary.ptr<std::uint8_t>(i);
    for (int j = 0; j < L.size_y; ++j) {
      const float* centre = padded_.data() + (i + pad_) * py + (j + pad_);
      bool ok = known[j] != 0;
      // patch moments, heights relative to the centre cell
      int n = 0;
      float sx = 0, sy = 0, sz = 0, sxx = 0, sxy = 0, syy = 0, sxz = 0, syz = 0, szz = 0;
      float zmin = 0, zmax = 0;
      if (ok) {
        const float zc = *centre;
        for (const Offset& o : patch_) {
          const float z = centre[o.delta];
          if (std::isnan(z)) continue;
          const float dz = z - zc;
          ++n;
          sx += o.dx;
          sy += o.dy;
          sz += dz;
          sxx += o.dx * o.dx;
          sxy += o.dx * o.dy;
          syy += o.dy * o.dy;
          sxz += o.dx * dz;
          syz += o.dy * dz;
          szz += dz * dz;
          zmin = std::min(zmin, dz);
          zmax = std::max(zmax, dz);
        }
        ok = n >= min_cells;
      }
      if (!ok) {
        nx[j] = ny[j] = nz[j] = slope[j] = curv[j] = rough[j] = step[j] = unc[j] = kNaN;
        score[j] = 0.0f;
        bin[j] = 0;
        continue;
      }
      // PCA: normal = eigenvector of the smallest eigenvalue of the patch covariance
      const double inv_n = 1.0 / n;
      const double mx = sx * inv_n, my = sy * inv_n, mz = sz * inv_n;
      Eigen::Matrix3d cov;
      cov(0, 0) = sxx * inv_n - mx * mx;
      cov(0, 1) = sxy * inv_n - mx * my;
      cov(0, 2) = sxz * inv_n - mx * mz;
      cov(1, 1) = syy * inv_n - my * my;
      cov(1, 2) = syz * inv_n - my * mz;
      cov(2, 2) = szz * inv_n - mz * mz;
      cov(1, 0) = cov(0, 1);
      cov(2, 0) = cov(0, 2);
      cov(2, 1) = cov(1, 2);
      Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig;
      eig.computeDirect(cov);
      Eigen::Vector3d normal = eig.eigenvectors().col(0);
      if (normal.z() < 0.0) normal = -normal;
      const Eigen::Vector3d lambda = eig.eigenvalues().cwiseMax(0.0);
      const double lambda_sum = lambda.sum();
      // roughness: largest deviation from the patch plane along the normal
      float dev_max = 0.0f;
      const float zc = *centre;
      const float fnx = static_cast<float>(normal.x()), fny = static_cast<float>(normal.y()),
                  fnz = static_cast<float>(normal.z());
      const float fmx = static_cast<float>(mx), fmy = static_cast<float>(my),
                  fmz = static_cast<float>(mz);
      for (const Offset& o : patch_) {
        const float z = centre[o.delta];
        if (std::isnan(z)) continue;
        const float dev = (o.dx - fmx) * fnx + (o.dy - fmy) * fny + (z - zc - fmz) * fnz;
        dev_max = std::max(dev_max, std::abs(dev));
      }
      nx[j] = fnx;
      ny[j] = fny;
      nz[j] = fnz;
      slope[j] = static_cast<float>(std::acos(std::clamp(normal.z(), -1.0, 1.0)));
      curv[j] = lambda_sum > 0.0 ? static_cast<float>(lambda(0) / lambda_sum) : 0.0f;
      rough[j] = dev_max;
      step[j] = zmax - zmin;
      if (obs[j]) {
        const double grad2 = (normal.x() * normal.x() + normal.y() * normal.y()) /
                             std::max(normal.z() * normal.z(), 1e-6);
        unc[j] = 2.0f * bound_sigma * static_cast<float>(std::sqrt(var[j] + grad2 * hor[j]));
      } else {
        unc[j] = static_cast<float>(c.filled_uncertainty_m) + fill_spread_.at<float>(i, j);
      }
      // eq 2.1 and eq 2.2
      const double penalty = c.slope_weight * slope[j] / c.slope_critical_rad +
                             c.curvature_weight * curv[j] / c.curvature_critical +
                             c.roughness_weight * rough[j] / c.roughness_critical_m +
                             c.step_weight * step[j] / c.step_critical_m +
                             c.uncertainty_weight * unc[j] / c.uncertainty_critical_m;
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
