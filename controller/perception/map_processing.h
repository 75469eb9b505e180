// Map processing (thesis Sec 2.1): submap extraction, hole filling, surface normals
// (Sec 2.1.1), geometric features, foothold score (eq 2.1) and its binary form (eq 2.2),
// and the unsafe-cell search along a segment that foothold generation needs (Sec 3.3.1).
// One file per job: map_processing.cc (configuration, submap extraction, Process),
// hole_filling.cc, map_features.cc (normals, features, score), unsafe_search.cc.
//
// Layers are cv::Mat of the submap size, row = x index, column = y index: element (i, j)
// is the cell with global index (min_index_x + i, min_index_y + j), centred at
// ((kx + 0.5) res, (ky + 0.5) res) in the odom frame.
//   observed      CV_8U   1 where the elevation map has a valid cell
//   known         CV_8U   1 where the elevation is observed or filled
//   elevation     CV_32F  [m] observed heights, holes filled, NaN where unknown
//   variance      CV_32F  [m^2] of the height: the map's s2 for observed cells; for filled
//                         cells (u / (2 k))^2, the variance whose bound width is the
//                         filled cell's uncertainty u = filled_uncertainty_m + the height
//                         spread below (k = map bound_sigma, 1 if that is 0); NaN where
//                         unknown
//   normal_x/y/z  CV_32F  unit surface normal (n_z > 0), PCA over normal_radius_m: the
//                         eigenvector of the smallest eigenvalue of the covariance of the
//                         known cell centres within the radius (Sec 2.1.1)
//   slope         CV_32F  [rad] acos(n_z)
//   curvature     CV_32F  [-] surface variation l0 / (l0 + l1 + l2) of that covariance
//                         (deviation of the patch from a plane)
//   roughness     CV_32F  [m] max |(p_i - mean) . n| over the patch (deviation along
//                         the normal)
//   step          CV_32F  [m] max - min height over the patch
//   uncertainty   CV_32F  [m] upper - lower bound = 2 k sqrt(s2 + |grad h|^2 s2_xy) for
//                         observed cells (k = map bound_sigma); for filled cells
//                         filled_uncertainty_m plus the height spread (max - min) of the
//                         observed cells within max_fill_distance_m + inpaint_radius_m
//                         (a hole beside a step could be at either height)
//   score         CV_32F  eq 2.1: s = max(1 - sum_i w_i v_i / v_crit_i, 0) over slope,
//                         curvature, roughness, step, uncertainty; 0 where unknown
//   binary        CV_8U   eq 2.2: 1 if s >= binary_threshold, else 0 (0 where unknown)
// Hole filling: holes within max_fill_distance_m (Euclidean) of an observed cell are
// filled in float precision by Telea's fast-marching inpainting (A. Telea, "An image
// inpainting technique based on the fast marching method", 2004): cells are filled in
// order of their arrival time T from the observed cells, each from the known cells
// within inpaint_radius_m, I(p) = sum_q w(p, q) (I(q) + grad I(q) . (p - q)) / sum w with
// w = direction * 1/|p - q|^2 * 1/(1 + |T(p) - T(q)|). The march stops once every fillable
// hole is filled. Only hole cells are written, observed cells keep their values bit for
// bit; farther holes stay unknown. (OpenCV's cv::inpaint computes the same kind of fill
// but on 8-bit images loses height precision, and on the whole image costs tens of ms;
// the tests cross-check this fill against cv::inpaint run in float.)
//
// Lifecycle: Configure() allocates and validates (throws std::invalid_argument).
// Process() does not allocate (every buffer is sized by Configure) and does not throw,
// but takes about a millisecond or more: run it in the perception thread, not the
// control loop. FindClosestUnsafe() is real-time safe (read-only, no allocation, no throw).
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <opencv2/core.hpp>
#include <vector>

#include "perception/elevation_map.h"

namespace stride::perception {

struct MapProcessingConfig {
  // submap centred on the requested position (clipped to the map size)
  double submap_length_x_m = 3.0;  // [m]
  double submap_length_y_m = 3.0;  // [m]
  // hole filling
  bool fill_holes = true;
  double inpaint_radius_m = 0.06;     // [m] Telea neighbourhood
  double max_fill_distance_m = 0.10;  // [m] holes farther from observed cells stay unknown
  // features
  double normal_radius_m = 0.06;  // [m] PCA patch radius (Sec 2.1.1)
  int min_patch_cells = 6;        // fewer known cells in the patch -> unknown
  // foothold score (eq 2.1): weight w_i and critical value v_crit_i per measure
  double slope_weight = 0.5;
  double slope_critical_rad = 0.7;
  double curvature_weight = 0.2;
  double curvature_critical = 0.2;  // [-] surface variation
  double roughness_weight = 0.3;
  double roughness_critical_m = 0.05;  // [m]
  double step_weight = 0.5;
  double step_critical_m = 0.12;  // [m]
  double uncertainty_weight = 0.2;
  double uncertainty_critical_m = 0.2;  // [m]
  double filled_uncertainty_m = 0.05;   // [m] uncertainty assigned to filled holes
  // binary score (eq 2.2)
  double binary_threshold = 0.5;  // s_thresh
  // unsafe-cell search
  bool unknown_is_unsafe = false;  // treat unknown cells as unsafe in the search

  bool operator==(const MapProcessingConfig&) const = default;
};

// Throws std::invalid_argument naming the field when a value is out of range.
void ValidateMapProcessingConfig(const MapProcessingConfig& config);

struct SubmapLayers {
  int min_index_x = 0, min_index_y = 0;  // global index of element (0, 0)
  int size_x = 0, size_y = 0;
  double resolution = 0.0;  // [m]
  cv::Mat observed, known, elevation, variance, normal_x, normal_y, normal_z, slope, curvature, roughness, step,
      uncertainty, score, binary;
};

struct ProcessStatus {
  int observed = 0;  // cells
  int filled = 0;    // hole cells filled by inpainting
  int known = 0;     // observed + filled
  int safe = 0;      // binary == 1
};

// Result of the search along p_start -> p_end (odom xy).
struct UnsafeSearchResult {
  bool found = false;            // an unsafe cell lies on the segment
  bool start_unsafe = false;     // the start cell itself is unsafe
  bool crossed_unknown = false;  // the segment passed unknown cells before any unsafe one
  bool left_submap = false;      // the segment left the submap before its end
  Eigen::Vector2d p_odom_unsafe_cell = Eigen::Vector2d::Zero();   // first unsafe cell centre
  Eigen::Vector2d p_odom_unsafe_entry = Eigen::Vector2d::Zero();  // where the segment enters it
  double distance_to_unsafe_m = 0.0;                              // |entry - start|
  // terrain edge in the unsafe run (first unsafe cell up to the next safe cell, followed
  // up to kUnsafeRunExtensionM past the segment's end when the run reaches it): the cell
  // boundary on the segment's line with the largest height change between neighbouring
  // cells
  Eigen::Vector2d p_odom_edge = Eigen::Vector2d::Zero();
  double distance_to_edge_m = 0.0;    // |edge - start|
  double edge_height_change_m = 0.0;  // signed, positive = terrain goes up along the segment
};

// An unsafe run that reaches the end of the searched segment is followed this far beyond
// it for the edge: the band the score marks around a step is 10-15 cm wide, and a search
// ending inside it before the riser would put the edge at the band's entry [m].
inline constexpr double kUnsafeRunExtensionM = 0.30;

// Closest unsafe cell along p_odom_start -> p_odom_end over `layers` (it reads known,
// binary and elevation): exact grid traversal (Amanatides and Woo) of the cells the
// segment passes, in order; a cell is unsafe when binary == 0, an unknown cell when
// config.unknown_is_unsafe. The search stops where the segment leaves the submap.
// Real-time safe: no allocation, no lock, no throw; work bounded by size_x + size_y
// cells. Empty layers, non-finite or absurdly far (> 1e6 cells) points: nothing found.
UnsafeSearchResult FindClosestUnsafe(const SubmapLayers& layers, const MapProcessingConfig& config,
                                     const Eigen::Vector2d& p_odom_start, const Eigen::Vector2d& p_odom_end);

class MapProcessor {
 public:
  // Allocates the layers for the submap of `map_config`'s resolution.
  void Configure(const MapProcessingConfig& config, const ElevationMapConfig& map_config);

  // Extracts the submap around p_odom_center from `map` and computes every layer.
  ProcessStatus Process(const ElevationMap& map, const Eigen::Vector2d& p_odom_center);

  const SubmapLayers& layers() const { return layers_; }
  const MapProcessingConfig& config() const { return config_; }

  // Closest unsafe cell along the segment on layers() (the free function above).
  UnsafeSearchResult FindClosestUnsafe(const Eigen::Vector2d& p_odom_start, const Eigen::Vector2d& p_odom_end) const;

  // Layer value at an odom position; NaN outside the submap.
  float Sample(const cv::Mat& layer, const Eigen::Vector2d& p_odom) const;

  // one cell of the PCA patch (public for the helpers in map_features.cc)
  struct PatchOffset {
    int delta;     // linear offset in the padded elevation buffer
    float dx, dy;  // [m]
  };

 private:
  // hole filling (hole_filling.cc)
  // sizes the fill scratch for the configured layers (resolution [m]); allocates
  void ConfigureHoleFilling(const MapProcessingConfig& config, double resolution);
  // fills elevation / known / fill_spread_ at the fillable holes (see above)
  void FillHoles();
  int MarkFillableHoles();           // returns the number of fillable holes
  float ArrivalTime(int p) const;    // eikonal update from the known 4-neighbours
  float InpaintCell(int p) const;    // Telea's weighted first-order estimate
  void UpdateHeightGradient(int q);  // fill_grad_i_ / _j_ of a known cell from its neighbours
  // features and score (map_features.cc)
  // sizes the padded buffers and the PCA patch (resolution [m]); allocates
  void ConfigureFeatures(const MapProcessingConfig& config, double resolution);
  // every layer from normal_x to binary, from elevation / known (bound_sigma: map's k)
  void ComputeFeatures(float bound_sigma);

  MapProcessingConfig config_;
  bool configured_ = false;
  SubmapLayers layers_;
  // scratch, allocated by Configure
  cv::Mat horizontal_, fill_spread_;
  // hole filling: grids padded by fill_pad_ cells (row stride fill_stride_), border
  // cells are never known and never entered
  int fill_pad_ = 0, fill_stride_ = 0;
  int fill_reach_ = 0;                                     // max_fill_distance in whole cells
  double max_fill_px2_ = 0.0;                              // (max_fill_distance / resolution)^2
  int spread_reach_ = 0;                                   // cells of the window for the filled-cell height spread
  std::vector<std::uint8_t> fill_state_;                   // FillState per padded cell
  std::vector<std::uint8_t> fill_target_;                  // 1: hole to be written back
  std::vector<float> fill_time_;                           // arrival time T [cells]
  std::vector<float> fill_height_;                         // [m]
  std::vector<float> fill_grad_i_, fill_grad_j_;           // [m / cell] height gradient of known cells
  std::vector<int> column_distance_;                       // rows to the nearest observed cell, capped
  std::vector<float> spread_lo_, spread_hi_, spread_row_;  // row-window min / max heights
  struct HeapEntry {
    float time;
    int index;
  };
  std::vector<HeapEntry> heap_;  // capacity fixed by Configure
  struct FillOffset {
    int delta;     // linear offset q - p in the padded fill grid
    float di, dj;  // q - p [cells]
    float inv_r, inv_r2;
  };
  std::vector<FillOffset> fill_patch_;
  // features
  int pad_ = 0;                       // padding (cells) of the padded elevation buffer
  std::vector<float> padded_;         // (size_x + 2 pad) x (size_y + 2 pad) heights, 0 = unknown
  std::vector<float> padded_weight_;  // same layout: 1 known, 0 unknown
  int padded_stride_ = 0;             // row stride of padded_
  std::vector<PatchOffset> patch_;
  int row_stride_ = 0;           // size_y rounded up to 4
  std::vector<float> row_sums_;  // kRowSums x row_stride_: patch moments of one row
};

}  // namespace stride::perception
