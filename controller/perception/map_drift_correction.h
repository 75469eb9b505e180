// Vertical drift correction of the elevation map from the stance feet (issue 12, item 4;
// the failure of thesis Sec 6.2 and ch. 7: the map drifts with the state estimate and
// footholds land on wrong heights).
//
// The map is fused at the state estimate's camera pose, so a cell holds the terrain in the
// estimator's odom frame as it was when the cell was measured: h_cell = h_true + e_z(t_meas),
// e_z the estimate's vertical error. A stance foot stands on the terrain now: its estimated
// contact point (foot centre minus the foot radius, straight down) is at
// z_c = h_true + e_z(now). So the residual of foot i
//   r_i = h_map(xy_i) - z_c,i = e_z(t_meas) - e_z(now)
// is the vertical drift since the cells under the foot were measured: the map wrong relative
// to the feet. The correction keeps the whole map in the current estimate's vertical frame
// (a robot-centric map, Fankhauser et al. 2014; the map-to-feet alignment of legged
// perception stacks): per update (each depth frame, before it is fused)
//   r   = mean r_i over the usable stance feet, less deadband_m towards 0 (a residual
//         within it is noise: the map is not moved, runs without drift stay as they were)
//   rho = clamp(rho - rate_gain r, +-max_rate_mps)          the drift rate [m/s]
//   dz  = clamp(rho dt - gain r, +-max_rate_mps dt),  dt = time since the previous update
//         (<= max_dt_s)
//   every valid cell's height += dz (ElevationMap::ShiftHeights)
// New frames are fused at the current estimate, so after the shift old and new cells agree.
// The shifts' sum S follows the estimate's drift e: a cell measured at t_m is off by
// (S(now) - S(t_m)) - (e(now) - e(t_m)), zero for every cell, whatever its age, once S
// tracks e. The proportional part removes an offset (factor 1 - gain per update) and
// follows a drift with a lag (at 15 Hz, gain 0.2 and cells 1 s old, 75 % of the rate).
// The integral part (rho, rate_gain > 0) follows a steady drift with no residual left
// where the cells under the feet keep their age (the unit test), but it is off by default:
// on a walk the residual sees a shift only through cells measured before it (fresh cells
// answer 0 whatever rho is), and in the drift scenario rho wound up to the rate bound and
// moved the map 25 cm. Without usable feet only rho dt is applied.
//
// A foot is usable when its stance bit is set (a swing foot never counts), the cell under
// its contact point is known with variance <= max_cell_variance_m2, every known cell within
// neighbourhood_radius_m of it (a square) lies within max_local_spread_m in height (no edge
// under or beside the foot: a foot next to a riser would compare with the other level) and
// |r_i| <= max_residual_m (a wrong cell, a foot not yet on the ground). h_map(xy_i) is the
// mean of the known cells of that neighbourhood. Fewer than min_feet usable feet: rho is
// not updated. With enabled = false the residuals are measured (and reported) but the map is
// never shifted: the "before" of the remedy.
//
// Lifecycle: Configure (validates: std::invalid_argument naming the field) -> Reset ->
// Update per frame. Update does not allocate, lock or throw.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstdint>

#include "perception/elevation_map.h"

namespace stride::perception {

inline constexpr int kDriftFeet = 4;  // legs LF RF LH RH

struct MapDriftCorrectionConfig {
  bool enabled = true;                   // shift the map (false: measure only)
  double gain = 0.2;                     // [1] fraction of the mean residual removed per update, (0, 1]
  double rate_gain = 0.0;                // [1/s] integral gain of the drift rate per update, [0, 10] (0: P only)
  double deadband_m = 0.005;             // [m] mean residual ignored (noise), [0, 0.1]
  double max_rate_mps = 0.05;            // [m/s] bound of the correction's speed
  double max_dt_s = 0.2;                 // [s] longest gap credited to the rate bound
  double max_residual_m = 0.08;          // [m] a foot farther off the map is not used
  double max_cell_variance_m2 = 4e-4;    // [m^2] (2 cm sigma) a less certain cell is not used
  double neighbourhood_radius_m = 0.04;  // [m] half side of the square of cells around the foot
  double max_local_spread_m = 0.03;      // [m] max - min height of that square's known cells
  int min_feet = 1;                      // usable stance feet needed for a correction
  bool operator==(const MapDriftCorrectionConfig&) const = default;
};

// Throws std::invalid_argument naming the field when a value is out of range.
void ValidateMapDriftCorrectionConfig(const MapDriftCorrectionConfig& config);

// Why a foot was (not) used in one update.
enum class DriftFoot : std::uint8_t {
  kUsed,
  kSwing,        // stance bit clear
  kUnknownCell,  // outside the window, unknown or too uncertain
  kEdge,         // the neighbourhood's height spread is too large
  kGated,        // |r_i| > max_residual_m
};

struct MapDriftUpdate {
  std::array<double, kDriftFeet> residual_m{};  // r_i [m]; NaN where the foot has no cell
  std::array<DriftFoot, kDriftFeet> foot{};
  int feet_used = 0;
  double mean_residual_m = 0.0;  // r over the used feet [m] (NaN: none used)
  double shift_m = 0.0;          // dz applied to the map [m]
  double rate_mps = 0.0;         // rho after the update [m/s]
  double offset_m = 0.0;         // sum of every dz so far [m]
};

struct MapDriftCounters {
  std::uint64_t updates = 0;
  std::uint64_t corrections = 0;        // updates with at least min_feet usable feet
  std::uint64_t rate_limited = 0;       // corrections cut by max_rate_mps
  std::array<std::uint64_t, 5> feet{};  // per DriftFoot value, over all updates and legs
};

class MapDriftCorrector {
 public:
  void Configure(const MapDriftCorrectionConfig& config);
  void Reset();  // offset and counters to 0, no previous update

  // One update at time t_s [s] on `map` (shifted in place when enabled): contact point
  // p_odom_contact[leg] [m, odom frame] (the foot centre minus the foot radius in z), leg
  // `leg` in stance when bit `leg` of stance_mask is set. Real-time safe.
  MapDriftUpdate Update(ElevationMap& map, const std::array<Eigen::Vector3d, kDriftFeet>& p_odom_contact,
                        std::uint8_t stance_mask, double t_s);

  const MapDriftCorrectionConfig& config() const { return config_; }
  double offset_m() const { return offset_m_; }
  double rate_mps() const { return rate_mps_; }
  const MapDriftCounters& counters() const { return counters_; }

 private:
  MapDriftCorrectionConfig config_;
  bool configured_ = false;
  bool have_previous_ = false;
  double previous_t_s_ = 0.0;
  double offset_m_ = 0.0;
  double rate_mps_ = 0.0;
  MapDriftCounters counters_;
};

}  // namespace stride::perception
