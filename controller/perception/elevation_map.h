// Robot-centric 2.5D elevation map fused from depth images (thesis ch. 2; the
// probabilistic mapping of Fankhauser et al.).
//
// Grid: axis-aligned in the odom frame, cells of resolution_m; a cell with integer
// global index (kx, ky) covers [kx, kx + 1) * res x [ky, ky + 1) * res and has its centre
// at ((kx + 0.5) res, (ky + 0.5) res). The map holds the nx x ny cells around the robot
// (nx = round(length_x_m / res)); Move() slides this window with the robot. Storage is a
// circular buffer: cell (kx, ky) lives in slot (kx mod nx, ky mod ny), so moving never
// copies cells, it only clears the slots that enter the window.
//
// Per cell: height h [m] (odom z), height variance s2 [m^2], horizontal variance
// [m^2] (grows with robot yaw/translation uncertainty), and the scan that last touched it.
//
// Per point (pixel with depth z, camera-frame ray r = ((u-cx)/fx, (v-cy)/fy, 1)):
//   p_odom = t + R (z r),  with T_odom_camera = (R, t) from the state estimate;
//   sensor:  sigma_z = z^2 sigma_d / (fx B) along the planar depth (stereo disparity
//            model), lateral sigma = z sigma_px / f;
//   height variance sp2 = e_z^T (R S_camera R^T) e_z + J S_pose J^T, with
//            J = [0 0 1 | (d_y, -d_x, 0)], d = p_odom - t, S_pose the 6x6 covariance of
//            the camera pose (translation, then rotation about the odom axes, left
//            perturbation T = Exp(delta) T_est).
// Per-cell fusion (1-D Kalman filter with a Mahalanobis gate on the innovation):
//   empty cell:            h = p_z, s2 = sp2;
//   (p_z - h)^2 <= g^2 (s2 + sp2):  h = (s2 p_z + sp2 h) / (s2 + sp2),
//                                    s2 = s2 sp2 / (s2 + sp2), s2 >= min_variance;
//   outside the gate, cell already touched in this scan: a higher point replaces the
//                          cell (vertical surfaces keep their top), a lower one is ignored;
//   outside the gate, older cell: s2 += multi_height_noise (repeated disagreement
//                          over scans re-initialises the cell through the gate).
// Robot motion: AddMotionUncertainty() adds the state estimate's translation variance to
// every cell and yaw variance times the squared distance to the robot to the
// horizontal variance; a cell whose s2 exceeds max_variance is invalidated.
// Bounds: upper/lower = h +- bound_sigma * sqrt(s2) (see map_processing.h for the
// uncertainty layer that also uses the horizontal variance).
// Self-filter: points within self_filter_margin_m of a body primitive (capsules,
// spheres as zero-length capsules, oriented boxes in the odom frame) are dropped.
// Visibility cleanup (optional): cells that a measurement ray passes clearly below
// (lower bound above the ray) and that this scan did not measure are invalidated.
//
// Lifecycle: Configure() allocates and validates (throws std::invalid_argument);
// Move(), AddMotionUncertainty() and Fuse() are real-time safe: no allocation, no
// exceptions, status values and counters instead.
#pragma once

#include <Eigen/Geometry>
#include <cstdint>
#include <span>
#include <vector>

#include "hal/depth_image.h"

namespace stride::perception {

struct ElevationMapConfig {
  // grid
  double length_x_m = 3.0;     // [m] along odom x
  double length_y_m = 3.0;     // [m] along odom y
  double resolution_m = 0.02;  // [m] cell size
  // sensor noise model for the point variance (stereo: disparity noise)
  double sensor_baseline_m = 0.050;         // [m]
  double sensor_sigma_disparity_px = 0.08;  // [px] in pixels of the fused image
  double sensor_lateral_sigma_px = 0.5;     // [px] pixel-position uncertainty
  double min_range_m = 0.17;                // [m] planar depth; nearer points are dropped
  double max_range_m = 4.0;                 // [m] planar depth; farther points are dropped
  int pixel_stride = 1;                     // [px] use every n-th row and column
  // points far above/below the robot base are not terrain (ceilings, spurious depth)
  double min_height_relative_m = -2.0;  // [m] relative to the base position given to Move
  double max_height_relative_m = 1.0;   // [m]
  // fusion
  double mahalanobis_threshold = 2.5;   // [sigma] gate on the innovation
  double multi_height_noise_m2 = 9e-7;  // [m^2] inflation of an older outvoted cell
  double min_variance_m2 = 1e-6;        // [m^2] floor of the cell variance
  double max_variance_m2 = 0.01;        // [m^2] cells above are invalidated
  double bound_sigma = 2.0;             // [sigma] upper/lower bound width
  // self-filter
  double self_filter_margin_m = 0.02;  // [m] added to every body primitive
  // visibility cleanup
  bool visibility_cleanup = false;
  int visibility_pixel_stride = 4;    // [px] rays traced (every n-th row and column)
  double visibility_margin_m = 0.03;  // [m] the ray must pass this far below the bound

  bool operator==(const ElevationMapConfig&) const = default;
};

// Throws std::invalid_argument naming the field when a value is out of range.
void ValidateElevationMapConfig(const ElevationMapConfig& config);

// Camera pose from the state estimate (never simulator truth) with its uncertainty.
struct CameraPoseEstimate {
  Eigen::Isometry3d T_odom_camera = Eigen::Isometry3d::Identity();  // optical frame
  // [m^2, rad^2] order (t_x, t_y, t_z, rot_x, rot_y, rot_z), rotation about odom axes
  Eigen::Matrix<double, 6, 6> covariance = Eigen::Matrix<double, 6, 6>::Zero();
};

// Robot body primitives in the odom frame for the self-filter.
struct BodyCapsule {
  Eigen::Vector3d p_odom_a = Eigen::Vector3d::Zero();  // [m] segment end
  Eigen::Vector3d p_odom_b = Eigen::Vector3d::Zero();  // [m] (== a for a sphere)
  double radius_m = 0.0;
};
struct BodyBox {
  Eigen::Isometry3d T_odom_box = Eigen::Isometry3d::Identity();  // box centre and axes
  Eigen::Vector3d half_extents_m = Eigen::Vector3d::Zero();
};

// One depth frame to fuse: what the HAL's DepthFrame and the state estimate provide.
struct DepthFrameInput {
  hal::DepthImageView depth;                   // planar depth [m], 0/NaN = no data
  hal::PinholeIntrinsics intrinsics;           // must match the image size
  double timestamp_s = 0.0;                    // [s] capture time (controller clock)
  CameraPoseEstimate camera;                   // at timestamp_s
  std::span<const BodyCapsule> body_capsules;  // legs etc. at timestamp_s
  std::span<const BodyBox> body_boxes;
};

enum class FuseCode { kOk, kNotConfigured, kBadInput };

struct FuseStatus {
  FuseCode code = FuseCode::kOk;
  int pixels_valid = 0;   // pixels with depth (after the stride)
  int dropped_range = 0;  // outside [min_range, max_range]
  int dropped_outside_map = 0;
  int dropped_height = 0;      // outside the height limits
  int dropped_self = 0;        // on the robot's body
  int initialised = 0;         // empty cells that took a point
  int fused = 0;               // Kalman updates
  int replaced_higher = 0;     // higher point replaced a cell of this scan
  int ignored_lower = 0;       // lower point outside the gate in this scan
  int inflated = 0;            // older cell outvoted: variance inflated
  int cleared_visibility = 0;  // cells removed by the visibility cleanup
};

// Uncertainty added by robot motion since the last call (from the state estimate).
struct MotionUncertainty {
  double translation_xy_variance_m2 = 0.0;  // [m^2] horizontal
  double translation_z_variance_m2 = 0.0;   // [m^2] vertical, added to every height
  double yaw_variance_rad2 = 0.0;           // [rad^2] horizontal, times distance^2
};

class ElevationMap {
 public:
  // Allocates the grid; throws std::invalid_argument on a bad config.
  void Configure(const ElevationMapConfig& config);
  // Empties every cell (keeps the window position).
  void Reset();

  // Centres the window on the robot base (odom frame). Cells that stay in the window
  // keep their odom heights; cells entering it start empty. Real-time safe.
  void Move(const Eigen::Vector3d& p_odom_base);
  // Grows the cells' variances by the robot's motion uncertainty. Real-time safe.
  void AddMotionUncertainty(const MotionUncertainty& motion);
  // Adds dz [m] to the height of every valid cell (variances unchanged): the map's
  // vertical frame moved, e.g. a drift correction (perception/map_drift_correction.h).
  // A non-finite dz does nothing. Real-time safe.
  void ShiftHeights(double dz);
  // Fuses one depth frame. Real-time safe.
  FuseStatus Fuse(const DepthFrameInput& frame);

  // geometry
  const ElevationMapConfig& config() const { return config_; }
  int size_x() const { return nx_; }
  int size_y() const { return ny_; }
  double resolution() const { return res_; }
  // global index of the window's first cell (the window is [min, min + size))
  int min_index_x() const { return min_kx_; }
  int min_index_y() const { return min_ky_; }
  const Eigen::Vector3d& p_odom_base() const { return p_odom_base_; }
  // global cell index of an odom position (floor(p / res))
  int GlobalIndexX(double x_odom) const;
  int GlobalIndexY(double y_odom) const;
  bool InWindow(int kx, int ky) const {
    return kx >= min_kx_ && kx < min_kx_ + nx_ && ky >= min_ky_ && ky < min_ky_ + ny_;
  }
  Eigen::Vector2d CellCenter(int kx, int ky) const { return {(kx + 0.5) * res_, (ky + 0.5) * res_}; }

  // cell access by global index (must be InWindow)
  bool IsValid(int kx, int ky) const { return valid_[Slot(kx, ky)] != 0; }
  float Height(int kx, int ky) const { return height_[Slot(kx, ky)]; }      // [m]
  float Variance(int kx, int ky) const { return variance_[Slot(kx, ky)]; }  // [m^2]
  float HorizontalVariance(int kx, int ky) const { return horizontal_[Slot(kx, ky)]; }
  float UpperBound(int kx, int ky) const;  // h + bound_sigma sigma [m]
  float LowerBound(int kx, int ky) const;  // h - bound_sigma sigma [m]
  // scans fused so far (the id of the last one)
  std::uint32_t scan_count() const { return scan_; }
  double last_timestamp() const { return last_timestamp_; }
  int CountValid() const;

  // The storage behind the accessors above, for loops over many cells: slot
  // Slot(kx, ky) = (kx mod size_x) size_y + (ky mod size_y) of each array (the window
  // wraps around, so consecutive ky of one kx are consecutive slots up to ky mod size_y
  // = size_y - 1).
  int Slot(int kx, int ky) const {
    int sx = kx % nx_, sy = ky % ny_;
    if (sx < 0) sx += nx_;
    if (sy < 0) sy += ny_;
    return sx * ny_ + sy;
  }
  const std::uint8_t* valid_slots() const { return valid_.data(); }
  const float* height_slots() const { return height_.data(); }
  const float* variance_slots() const { return variance_.data(); }
  const float* horizontal_slots() const { return horizontal_.data(); }

 private:
  void ClearSlot(int slot);
  void ClearColumnX(int kx);  // all cells with this kx
  void ClearRowY(int ky);     // all cells with this ky
  int CleanVisibility(const Eigen::Vector3d& p_odom_camera, const Eigen::Vector3d& p_odom_point);

  ElevationMapConfig config_;
  bool configured_ = false;
  int nx_ = 0, ny_ = 0;
  double res_ = 0.0;
  int min_kx_ = 0, min_ky_ = 0;
  Eigen::Vector3d p_odom_base_ = Eigen::Vector3d::Zero();
  std::uint32_t scan_ = 0;
  double last_timestamp_ = 0.0;

  std::vector<float> height_;
  std::vector<float> variance_;
  std::vector<float> horizontal_;
  std::vector<std::uint32_t> scan_of_;
  std::vector<std::uint8_t> valid_;
};

}  // namespace stride::perception
