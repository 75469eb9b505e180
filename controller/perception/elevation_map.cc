#include "perception/elevation_map.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace stride::perception {
namespace {

// squared distance from p to the segment [a, b]
double SquaredDistanceToSegment(const Eigen::Vector3d& p, const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  const Eigen::Vector3d ab = b - a;
  const double len2 = ab.squaredNorm();
  double t = len2 > 0.0 ? (p - a).dot(ab) / len2 : 0.0;
  t = std::clamp(t, 0.0, 1.0);
  return (a + t * ab - p).squaredNorm();
}

}  // namespace

void ValidateElevationMapConfig(const ElevationMapConfig& c) {
  auto fail = [](const std::string& m) { throw std::invalid_argument("elevation_map: " + m); };
  if (!(c.resolution_m > 0.0)) fail("resolution_m must be > 0 (default 0.02)");
  if (!(c.length_x_m >= 2 * c.resolution_m && c.length_y_m >= 2 * c.resolution_m)) {
    fail("length_x_m and length_y_m must be at least two cells");
  }
  if (c.length_x_m / c.resolution_m > 4096 || c.length_y_m / c.resolution_m > 4096) {
    fail("the grid must have at most 4096 cells per side");
  }
  if (!(c.sensor_baseline_m > 0.0)) fail("sensor_baseline_m must be > 0");
  if (!(c.sensor_sigma_disparity_px > 0.0)) fail("sensor_sigma_disparity_px must be > 0");
  if (!(c.sensor_lateral_sigma_px >= 0.0)) fail("sensor_lateral_sigma_px must be >= 0");
  if (!(c.min_range_m >= 0.0 && c.max_range_m > c.min_range_m)) {
    fail("need 0 <= min_range_m < max_range_m");
  }
  if (c.pixel_stride < 1) fail("pixel_stride must be >= 1");
  if (!(c.max_height_relative_m > c.min_height_relative_m)) {
    fail("need min_height_relative_m < max_height_relative_m");
  }
  if (!(c.mahalanobis_threshold > 0.0)) fail("mahalanobis_threshold must be > 0 (2.5)");
  if (!(c.multi_height_noise_m2 >= 0.0)) fail("multi_height_noise_m2 must be >= 0");
  if (!(c.min_variance_m2 > 0.0 && c.max_variance_m2 > c.min_variance_m2)) {
    fail("need 0 < min_variance_m2 < max_variance_m2");
  }
  if (!(c.bound_sigma >= 0.0)) fail("bound_sigma must be >= 0");
  if (!(c.self_filter_margin_m >= 0.0)) fail("self_filter_margin_m must be >= 0");
  if (c.visibility_pixel_stride < 1) fail("visibility_pixel_stride must be >= 1");
  if (!(c.visibility_margin_m >= 0.0)) fail("visibility_margin_m must be >= 0");
}

void ElevationMap::Configure(const ElevationMapConfig& config) {
  ValidateElevationMapConfig(config);
  config_ = config;
  res_ = config.resolution_m;
  nx_ = static_cast<int>(std::lround(config.length_x_m / res_));
  ny_ = static_cast<int>(std::lround(config.length_y_m / res_));
  const size_t n = static_cast<size_t>(nx_) * ny_;
  height_.assign(n, 0.0f);
  variance_.assign(n, 0.0f);
  horizontal_.assign(n, 0.0f);
  scan_of_.assign(n, 0);
  valid_.assign(n, 0);
  configured_ = true;
  p_odom_base_.setZero();
  min_kx_ = GlobalIndexX(0.0) - nx_ / 2;
  min_ky_ = GlobalIndexY(0.0) - ny_ / 2;
  Reset();
}

void ElevationMap::Reset() {
  std::fill(valid_.begin(), valid_.end(), 0);
  std::fill(height_.begin(), height_.end(), 0.0f);
  std::fill(variance_.begin(), variance_.end(), 0.0f);
  std::fill(horizontal_.begin(), horizontal_.end(), 0.0f);
  std::fill(scan_of_.begin(), scan_of_.end(), 0);
  scan_ = 0;
}

int ElevationMap::GlobalIndexX(double x) const { return static_cast<int>(std::floor(x / res_)); }
int ElevationMap::GlobalIndexY(double y) const { return static_cast<int>(std::floor(y / res_)); }

void ElevationMap::ClearSlot(int slot) {
  valid_[slot] = 0;
  height_[slot] = 0.0f;
  variance_[slot] = 0.0f;
  horizontal_[slot] = 0.0f;
  scan_of_[slot] = 0;
}

void ElevationMap::ClearColumnX(int kx) {
  for (int ky = min_ky_; ky < min_ky_ + ny_; ++ky) ClearSlot(Slot(kx, ky));
}

void ElevationMap::ClearRowY(int ky) {
  for (int kx = min_kx_; kx < min_kx_ + nx_; ++kx) ClearSlot(Slot(kx, ky));
}

void ElevationMap::Move(const Eigen::Vector3d& p_odom_base) {
  if (!configured_) return;
  p_odom_base_ = p_odom_base;
  const int new_min_kx = GlobalIndexX(p_odom_base.x()) - nx_ / 2;
  const int new_min_ky = GlobalIndexY(p_odom_base.y()) - ny_ / 2;
  const int dx = new_min_kx - min_kx_, dy = new_min_ky - min_ky_;
  if (std::abs(dx) >= nx_ || std::abs(dy) >= ny_) {
    min_kx_ = new_min_kx;
    min_ky_ = new_min_ky;
    std::fill(valid_.begin(), valid_.end(), 0);
    return;
  }
  // slots of the columns/rows entering the window still hold the leaving cells
  if (dx != 0) {
    const int old_min = min_kx_;
    min_kx_ = new_min_kx;
    if (dx > 0) {
      for (int kx = old_min + nx_; kx < new_min_kx + nx_; ++kx) ClearColumnX(kx);
    } else {
      for (int kx = new_min_kx; kx < old_min; ++kx) ClearColumnX(kx);
    }
  }
  if (dy != 0) {
    const int old_min = min_ky_;
    min_ky_ = new_min_ky;
    if (dy > 0) {
      for (int ky = old_min + ny_; ky < new_min_ky + ny_; ++ky) ClearRowY(ky);
    } else {
      for (int ky = new_min_ky; ky < old_min; ++ky) ClearRowY(ky);
    }
  }
}

void ElevationMap::AddMotionUncertainty(const MotionUncertainty& motion) {
  if (!configured_) return;
  const double vz = std::max(0.0, motion.translation_z_variance_m2);
  const double vxy = std::max(0.0, motion.translation_xy_variance_m2);
  const double vyaw = std::max(0.0, motion.yaw_variance_rad2);
  for (int kx = min_kx_; kx < min_kx_ + nx_; ++kx) {
    const double dx = (kx + 0.5) * res_ - p_odom_base_.x();
    for (int ky = min_ky_; ky < min_ky_ + ny_; ++ky) {
      const int s = Slot(kx, ky);
      if (!valid_[s]) continue;
      const double dy = (ky + 0.5) * res_ - p_odom_base_.y();
      variance_[s] = static_cast<float>(variance_[s] + vz);
      horizontal_[s] = static_cast<float>(horizontal_[s] + vxy + vyaw * (dx * dx + dy * dy));
      if (variance_[s] > config_.max_variance_m2) ClearSlot(s);
    }
  }
}

void ElevationMap::ShiftHeights(double dz) {
  if (!configured_ || !std::isfinite(dz) || dz == 0.0) return;
  const float shift = static_cast<float>(dz);
  for (std::size_t s = 0; s < height_.size(); ++s) {
    if (valid_[s]) height_[s] += shift;
  }
}

float ElevationMap::UpperBound(int kx, int ky) const {
  const int s = Slot(kx, ky);
  return height_[s] + static_cast<float>(config_.bound_sigma) * std::sqrt(variance_[s]);
}

float ElevationMap::LowerBound(int kx, int ky) const {
  const int s = Slot(kx, ky);
  return height_[s] - static_cast<float>(config_.bound_sigma) * std::sqrt(variance_[s]);
}

int ElevationMap::CountValid() const {
  int n = 0;
  for (auto v : valid_) n += v;
  return n;
}

int ElevationMap::CleanVisibility(const Eigen::Vector3d& c, const Eigen::Vector3d& p) {
  // march along the ray's ground track; stop two cells short of the end point, where
  // the ray is about to hit the surface it measured
  const Eigen::Vector2d d(p.x() - c.x(), p.y() - c.y());
  const double len = d.norm();
  const int steps = static_cast<int>(len / res_) - 2;
  int cleared = 0;
  const float bound_sigma = static_cast<float>(config_.bound_sigma);
  for (int i = 1; i <= steps; ++i) {
    const double t = i * res_ / len;
    const int kx = GlobalIndexX(c.x() + t * d.x());
    const int ky = GlobalIndexY(c.y() + t * d.y());
    if (!InWindow(kx, ky)) continue;
    const int s = Slot(kx, ky);
    if (!valid_[s] || scan_of_[s] == scan_) continue;
    const double z_ray = c.z() + t * (p.z() - c.z());
    const float lower = height_[s] - bound_sigma * std::sqrt(variance_[s]);
    if (lower > z_ray + config_.visibility_margin_m) {
      ClearSlot(s);
      ++cleared;
    }
  }
  return cleared;
}

FuseStatus ElevationMap::Fuse(const DepthFrameInput& frame) {
  FuseStatus st;
  if (!configured_) {
    st.code = FuseCode::kNotConfigured;
    return st;
  }
  const hal::PinholeIntrinsics& k = frame.intrinsics;
  const hal::DepthImageView& img = frame.depth;
  if (!k.Valid() || img.data == nullptr || img.width != k.width || img.height != k.height ||
      img.row_stride < img.width || !frame.camera.T_odom_camera.matrix().allFinite() ||
      !frame.camera.covariance.allFinite()) {
    st.code = FuseCode::kBadInput;
    return st;
  }
  ++scan_;
  if (scan_ == 0) scan_ = 1;  // 0 marks "never"; after 2^32 scans ids only repeat
  last_timestamp_ = frame.timestamp_s;

  const Eigen::Matrix3d R = frame.camera.T_odom_camera.linear();
  const Eigen::Vector3d t = frame.camera.T_odom_camera.translation();
  const Eigen::Matrix<double, 6, 6>& S = frame.camera.covariance;
  // odom up direction in the camera frame
  const Eigen::Vector3d g = R.transpose().col(2);
  const double fb = k.fx * config_.sensor_baseline_m;
  const double depth_var_coeff = config_.sensor_sigma_disparity_px * config_.sensor_sigma_disparity_px / (fb * fb);
  const double lat_x = config_.sensor_lateral_sigma_px / k.fx;
  const double lat_y = config_.sensor_lateral_sigma_px / k.fy;
  const double lateral_coeff = lat_x * lat_x * g.x() * g.x() + lat_y * lat_y * g.y() * g.y();
  const double z_min = p_odom_base_.z() + config_.min_height_relative_m;
  const double z_max = p_odom_base_.z() + config_.max_height_relative_m;
  const double gate2 = config_.mahalanobis_threshold * config_.mahalanobis_threshold;
  const float min_var = static_cast<float>(config_.min_variance_m2);
  const float multi_noise = static_cast<float>(config_.multi_height_noise_m2);

  // bounding box of the robot body, to test only the few points near it
  const double margin = config_.self_filter_margin_m;
  Eigen::AlignedBox3d body_box;
  for (const BodyCapsule& c : frame.body_capsules) {
    const Eigen::Vector3d r = Eigen::Vector3d::Constant(c.radius_m + margin);
    body_box.extend(c.p_odom_a - r).extend(c.p_odom_a + r);
    body_box.extend(c.p_odom_b - r).extend(c.p_odom_b + r);
  }
  for (const BodyBox& b : frame.body_boxes) {
    const Eigen::Vector3d h = b.half_extents_m.array() + margin;
    const Eigen::Vector3d extent = b.T_odom_box.linear().cwiseAbs() * h;
    body_box.extend(b.T_odom_box.translation() - extent);
    body_box.extend(b.T_odom_box.translation() + extent);
  }
  auto on_body = [&](const Eigen::Vector3d& p) {
    if (body_box.isEmpty() || !body_box.contains(p)) return false;
    for (const BodyCapsule& c : frame.body_capsules) {
      const double r = c.radius_m + margin;
      if (SquaredDistanceToSegment(p, c.p_odom_a, c.p_odom_b) <= r * r) return true;
    }
    for (const BodyBox& b : frame.body_boxes) {
      const Eigen::Vector3d q = b.T_odom_box.inverse() * p;
      if ((q.cwiseAbs().array() <= b.half_extents_m.array() + margin).all()) return true;
    }
    return false;
  };

  const int stride = config_.pixel_stride;
  const int vis_stride = config_.visibility_pixel_stride;
  for (int v = 0; v < k.height; v += stride) {
    const double y_n = (v - k.cy) / k.fy;
    const Eigen::Vector3d row_dir = R.col(1) * y_n + R.col(2);
    const double g_row = g.y() * y_n + g.z();
    const float* depth_row = img.data + static_cast<std::ptrdiff_t>(v) * img.row_stride;
    for (int u = 0; u < k.width; u += stride) {
      const float zf = depth_row[u];
      if (!hal::IsValidDepth(zf)) continue;
      ++st.pixels_valid;
      const double z = zf;
      if (z < config_.min_range_m || z > config_.max_range_m) {
        ++st.dropped_range;
        continue;
      }
      const double x_n = (u - k.cx) / k.fx;
      const Eigen::Vector3d d = z * (row_dir + R.col(0) * x_n);  // camera -> point, odom
      const Eigen::Vector3d p = t + d;
      const int kx = GlobalIndexX(p.x()), ky = GlobalIndexY(p.y());
      if (!InWindow(kx, ky)) {
        ++st.dropped_outside_map;
        continue;
      }
      if (p.z() < z_min || p.z() > z_max) {
        ++st.dropped_height;
        continue;
      }
      if (on_body(p)) {
        ++st.dropped_self;
        continue;
      }
      if (config_.visibility_cleanup && u % vis_stride == 0 && v % vis_stride == 0) {
        st.cleared_visibility += CleanVisibility(t, p);
      }

      // point height variance: sensor along the ray and laterally, then the pose
      const double g_r = g_row + g.x() * x_n;
      const double z2 = z * z;
      const double var_sensor = depth_var_coeff * z2 * z2 * g_r * g_r + lateral_coeff * z2;
      const double jx = d.y(), jy = -d.x();  // d height / d rotation about odom x, y
      const double var_pose = S(2, 2) + 2.0 * (S(2, 3) * jx + S(2, 4) * jy) + S(3, 3) * jx * jx +
                              2.0 * S(3, 4) * jx * jy + S(4, 4) * jy * jy;
      const float var_p = std::max(static_cast<float>(var_sensor + var_pose), min_var);
      const float h_p = static_cast<float>(p.z());

      // per-cell Kalman fusion with the Mahalanobis gate
      const int s = Slot(kx, ky);
      if (!valid_[s]) {
        valid_[s] = 1;
        height_[s] = h_p;
        variance_[s] = var_p;
        horizontal_[s] = 0.0f;
        scan_of_[s] = scan_;
        ++st.initialised;
        continue;
      }
      const float h = height_[s], var = variance_[s];
      const float innovation = h_p - h;
      if (innovation * innovation > gate2 * (var + var_p)) {
        if (scan_of_[s] == scan_) {
          if (h_p > h) {
            height_[s] = h_p;
            variance_[s] = var_p;
            ++st.replaced_higher;
          } else {
            ++st.ignored_lower;
          }
        } else {
          variance_[s] = var + multi_noise;
          ++st.inflated;
        }
        continue;
      }
      height_[s] = (var * h_p + var_p * h) / (var + var_p);
      variance_[s] = std::max(var * var_p / (var + var_p), min_var);
      scan_of_[s] = scan_;
      ++st.fused;
    }
  }
  return st;
}

}  // namespace stride::perception
