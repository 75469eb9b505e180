// Wires the depth stream into the elevation map (thesis ch. 2): for each new frame
// the camera pose is the state estimate's base pose at the frame's exposure (its stamp;
// ControllerRuntime looks it up in the control loop's estimate history) composed with the
// frame's calibrated extrinsics (never the simulator's camera truth), the map window
// follows the base, the robot's legs are filtered out, the frame is fused, and every
// `process_every_n_frames` frames the map is processed into normals and foothold
// scores.
//
// The estimate's covariance, where the estimator has one (the EKF; ground truth has
// none), enters as in the robot-centric map of Fankhauser et al. 2014: the map lives in
// the estimator's odom frame, and what the feet need is the terrain relative to the
// robot's current estimate. So
//  - a frame's points carry the uncertainty of the camera's attitude (roll and pitch,
//    observable and bounded): CameraPoseCovariance, the rotation uncertainty of the base
//    about its origin, moving the camera on its lever arm;
//  - what drifts (position, yaw: unobservable, growing) goes into the cells already in
//    the map: before each frame, the growth of the estimate's position and yaw variance
//    since the previous frame (MotionUncertaintyBetween) is added to every cell
//    (ElevationMap::AddMotionUncertainty), so cells the camera no longer sees (under and
//    behind the robot) lose confidence as it walks, and a cell whose variance passes
//    elevation_map.max_variance_m2 is dropped. A covariance that shrank (a reset) adds
//    nothing.
//
// The map's vertical drift relative to the feet (issue 12, item 4): before each frame is
// fused, perception::MapDriftCorrector compares the map under the estimate's stance feet
// (TimedEstimate::stance_mask; contact points from the estimate's kinematics, the foot
// radius below the foot centre) with their estimated height and shifts the map by the
// smoothed, rate-bounded offset (config map_drift_correction; enabled: false measures
// only). Each update is kept in drift_log() (preallocated for kDriftLogCapacity frames;
// later ones are counted, not kept).
//
// Lock-step: OnDepthFrame runs in the control thread between ticks, after the command
// is sent, so runs stay deterministic. Real time: it runs in the perception thread
// (app/perception_worker.h); processing takes milliseconds, never the control thread.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "estimation/estimate_history.h"
#include "hal/robot_types.h"
#include "model/robot_model.h"
#include "perception/elevation_map.h"
#include "perception/map_drift_correction.h"
#include "perception/map_processing.h"
#include "perception/perception_config.h"

namespace stride::app {

struct PerceptionStats {
  std::uint64_t frames_fused = 0;
  std::uint64_t frames_rejected = 0;  // bad size or the fusion refused the input
  std::uint64_t frames_processed = 0;
  std::uint64_t points_self_filtered = 0;
  int last_observed_cells = 0;
  int last_safe_cells = 0;
  // motion uncertainty added to the map's cells (frames with an estimate covariance)
  std::uint64_t motion_updates = 0;
  double motion_variance_z_m2 = 0.0;      // sum of the added height variances [m^2]
  double motion_variance_xy_m2 = 0.0;     // sum of the added horizontal variances [m^2]
  double motion_variance_yaw_rad2 = 0.0;  // sum of the added yaw variances [rad^2]
};

// The 6 x 6 covariance of the camera pose in perception::CameraPoseEstimate's convention
// (translation, then rotation about the odom axes at the camera) from the base's attitude
// covariance `theta_base` (estimation::BaseCovariance: R_true = R Exp(theta), base frame):
// the rotation about the odom axes is phi = R_odom_base theta, and a rotation about the
// base origin moves the camera by phi x r (r = R_odom_base p_base_camera), so
//   S = J Sigma_phi J^T,  J = [-[r]x ; I],  Sigma_phi = R Sigma_theta R^T.
// Position uncertainty is left out (robot-centric, see above). Real-time safe.
Eigen::Matrix<double, 6, 6> CameraPoseCovariance(const Eigen::Matrix3d& R_odom_base,
                                                 const Eigen::Vector3d& p_base_camera,
                                                 const Eigen::Matrix3d& theta_base);

// The uncertainty the robot's motion added between two estimates (e.g. two depth frames):
// the growth of the base position variance (horizontal: the mean of x and y; vertical: z)
// and of the yaw variance (rotation about the odom z axis, from theta with each estimate's
// R_odom_base), each clamped at 0. Real-time safe.
perception::MotionUncertainty MotionUncertaintyBetween(const estimation::BaseCovariance& before,
                                                       const Eigen::Matrix3d& R_odom_base_before,
                                                       const estimation::BaseCovariance& after,
                                                       const Eigen::Matrix3d& R_odom_base_after);

// One drift update (one depth frame), for map_drift.csv.
struct DriftLogRecord {
  double t_s = 0.0;                                         // frame stamp [s]
  std::array<double, perception::kDriftFeet> residual_m{};  // NaN: no cell / swing
  std::array<perception::DriftFoot, perception::kDriftFeet> foot{};
  int feet_used = 0;
  double mean_residual_m = 0.0;  // NaN: no foot used
  double shift_m = 0.0, offset_m = 0.0;
};
inline constexpr int kDriftLogCapacity = 20000;  // frames: 22 min at 15 Hz

class PerceptionPipeline {
 public:
  // The map window is centred `forward_offset_m` ahead of the base (along its heading).
  PerceptionPipeline(const perception::PerceptionConfig& config, int process_every_n_frames, double forward_offset_m,
                     const model::RobotModel& model);

  // `estimate` is the state estimate at the frame's exposure (header.stamp_ns): base pose,
  // joint positions and, when it has one, the covariance.
  void OnDepthFrame(const hal::DepthFrameHeader& header, const float* pixels,
                    const estimation::TimedEstimate& estimate);
  // Processes the current map now (e.g. at the end of a run).
  void ProcessNow();

  const perception::ElevationMap& map() const { return map_; }
  const perception::MapProcessor& processor() const { return processor_; }
  const PerceptionStats& stats() const { return stats_; }
  const perception::MapDriftCorrector& drift() const { return drift_; }
  const std::vector<DriftLogRecord>& drift_log() const { return drift_log_; }
  std::uint64_t drift_log_dropped() const { return drift_log_dropped_; }
  const perception::ProcessStatus& last_process_status() const { return last_status_; }

 private:
  void UpdateLegCapsules();

  const model::RobotModel& model_;
  model::RobotData data_;
  perception::ElevationMap map_;
  perception::MapProcessor processor_;
  perception::MapDriftCorrector drift_;
  std::vector<DriftLogRecord> drift_log_;  // reserved kDriftLogCapacity
  std::uint64_t drift_log_dropped_ = 0;
  int process_every_n_frames_ = 1;
  double forward_offset_m_ = 0.0;
  Eigen::Vector3d p_map_center_ = Eigen::Vector3d::Zero();
  std::array<perception::BodyCapsule, 3 * hal::kNumLegs> legs_{};
  // the covariance of the last frame's estimate, for the motion uncertainty
  bool have_previous_covariance_ = false;
  estimation::BaseCovariance previous_covariance_;
  Eigen::Matrix3d previous_R_odom_base_ = Eigen::Matrix3d::Identity();
  PerceptionStats stats_;
  perception::ProcessStatus last_status_;
};

// Writes PNG images of the processed layers (elevation, normal z, score, binary score),
// top view with x (forward) up and y (left) to the left, and map.csv with every known
// cell of the processed submap (odom x, y, observed, elevation, normal z, score, binary),
// and map_drift.csv with the drift log (t, offset, shift, mean residual, feet used, per leg
// residual and use: 0 used, 1 swing, 2 unknown cell, 3 edge, 4 gated; DriftFoot). Throws std::runtime_error naming a
// file it cannot write.
void WritePerceptionOutputs(const PerceptionPipeline& pipeline, const std::string& dir);

}  // namespace stride::app
