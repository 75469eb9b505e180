// How wrong the map's heights were relative to the feet in a run (issue 12, item 4), from
// the run's files, over the rows with t >= from_s (the criteria's settle_time_s):
//   foot_map_error     the map height under each stance foot minus the foot's estimated
//                      contact height, per depth frame before that frame's correction
//                      (map_drift.csv, the residual r_i of perception/map_drift_correction.h;
//                      feet used or gated, not those beside an edge): RMS, mean, max |.| [m]
//   foothold_height_error  each planned foothold on the map (planner_footholds.csv,
//                      placement safe / moved_to_safe / unsafe) against the scene's truth:
//                      the target (odom frame) moved into the world by the estimate's
//                      position error at that time (controller_ticks.csv est_p* minus
//                      sim_log.csv p*, nearest samples; the attitude error is left out),
//                      the foot radius below the target centre, minus the terrain height
//                      at that world xy (MuJoCo's ray on the run's scene.xml, terrain geoms
//                      only): RMS, mean, max |.| [m]
//   offset             the correction's final offset (map_drift.csv) [m]
// A run without map_drift.csv (no camera, an older controller) has nothing to score.
// Not for the real-time path.
#pragma once

#include <string>

namespace stride::runner {

struct Series;  // tools/runner/metrics.h

struct MapDriftAccuracy {
  std::string not_scored;   // non-empty: why nothing was scored
  bool correction = false;  // the controller shifted the map (controller_summary.json)
  int foot_samples = 0;
  double foot_map_error_rms_m = 0.0, foot_map_error_mean_m = 0.0, foot_map_error_max_m = 0.0;
  int footholds = 0;
  double foothold_height_error_rms_m = 0.0, foothold_height_error_mean_m = 0.0, foothold_height_error_max_m = 0.0;
  double final_offset_m = 0.0;
};

// `truth`: sim_log.csv, `ticks`: controller_ticks.csv (either may be empty: no foothold
// error then); `foot_radius_m` of the robot model.
MapDriftAccuracy ComputeMapDriftAccuracy(const std::string& run_dir, const Series& truth, const Series& ticks,
                                         double from_s, double foot_radius_m);

}  // namespace stride::runner
