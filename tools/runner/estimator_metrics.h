// The state estimator's accuracy in a run: the controller's estimate of the base
// (controller_ticks.csv, one row per walking tick: est_px/py/pz, est_vx/vy/vz, yaw, pitch,
// roll) against the simulator's truth (sim_log.csv: px..pz, qw..qz, vx..vz) at the tick's
// state stamp (interpolated between the two log rows around it: with realistic sensors
// the stamp is the joints' sampling time, between two control periods).
// Over the ticks with t >= from_s (the criteria's settle_time_s):
//   velocity_rms        sqrt(mean |v_est - v_true|^2), world frame, all three axes [m/s]
//                       (and horizontal_velocity_rms: x and y only)
//   roll_pitch_rms      sqrt(mean (e_roll^2 + e_pitch^2) / 2) [deg], e = est - true (ZYX angles)
//   drift               the estimator's frame is its own (position and yaw are not
//                       observable): only the change of the error over the window counts,
//                       e(end) - e(start); horizontal |dx, dy| and vertical |dz| [m], yaw
//                       (unwrapped) [deg], each also per metre walked
//   distance            the truth's horizontal path over the window, through the points
//                       where the base has moved kDistanceStepM from the previous one (the
//                       sway of a static walk, several cm per step, is not distance
//                       walked), plus the rest to the last sample [m]
// Drift per metre needs at least kMinDriftDistanceM walked (else NaN: not scored).
// Not for the real-time path.
#pragma once

#include <string>

namespace stride::runner {

struct Series;  // tools/runner/metrics.h

inline constexpr double kMinDriftDistanceM = 0.5;  // [m] walked, for drift per metre
inline constexpr double kDistanceStepM = 0.5;      // [m] resolution of the distance walked

struct EstimatorAccuracy {
  int samples = 0;                  // matched ticks in the window (0: nothing scored)
  std::string not_scored;           // why there is nothing to score (no ticks, no truth, ...)
  double from_s = 0.0, to_s = 0.0;  // the window's first and last matched tick [s]
  double distance_m = 0.0;
  double velocity_rms_mps = 0.0;
  double horizontal_velocity_rms_mps = 0.0;
  double roll_pitch_rms_deg = 0.0;
  double roll_pitch_max_deg = 0.0;
  double horizontal_drift_m = 0.0, vertical_drift_m = 0.0;
  double yaw_drift_deg = 0.0;  // signed
  // per metre walked (NaN below kMinDriftDistanceM)
  double horizontal_drift_fraction = 0.0, vertical_drift_fraction = 0.0;
  double yaw_drift_deg_per_m = 0.0;  // |yaw drift| / distance
};

// `truth`: sim_log.csv; `ticks`: controller_ticks.csv (either may be empty).
EstimatorAccuracy ComputeEstimatorAccuracy(const Series& truth, const Series& ticks, double from_s);

}  // namespace stride::runner
