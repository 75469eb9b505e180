// Wires the depth stream into the elevation map (thesis ch. 2): for each new frame
// the camera pose is the state estimate's base pose composed with the frame's
// calibrated extrinsics (never the simulator's camera truth), the map window follows
// the base, the robot's legs are filtered out, the frame is fused, and every
// `process_every_n_frames` frames the map is processed into normals and foothold
// scores.
//
// Lock-step: OnDepthFrame runs in the control thread between ticks, after the command
// is sent, so runs stay deterministic. Real time: it runs in the perception thread
// (app/perception_worker.h); processing takes milliseconds, never the control thread.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "hal/robot_types.h"
#include "model/robot_model.h"
#include "perception/elevation_map.h"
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
};

class PerceptionPipeline {
 public:
  // The map window is centred `forward_offset_m` ahead of the base (along its heading).
  PerceptionPipeline(const perception::PerceptionConfig& config, int process_every_n_frames,
                     double forward_offset_m, const model::RobotModel& model);

  // `base` and joint positions `q` are the state estimate at the frame's time.
  void OnDepthFrame(const hal::DepthFrameHeader& header, const float* pixels,
                    const model::BaseState& base, const model::Vector12& q);
  // Processes the current map now (e.g. at the end of a run).
  void ProcessNow();

  const perception::ElevationMap& map() const { return map_; }
  const perception::MapProcessor& processor() const { return processor_; }
  const PerceptionStats& stats() const { return stats_; }
  const perception::ProcessStatus& last_process_status() const { return last_status_; }

 private:
  void UpdateLegCapsules();

  const model::RobotModel& model_;
  model::RobotData data_;
  perception::ElevationMap map_;
  perception::MapProcessor processor_;
  int process_every_n_frames_ = 1;
  double forward_offset_m_ = 0.0;
  Eigen::Vector3d p_map_center_ = Eigen::Vector3d::Zero();
  std::array<perception::BodyCapsule, 3 * hal::kNumLegs> legs_{};
  PerceptionStats stats_;
  perception::ProcessStatus last_status_;
};

// Writes PNG images of the processed layers (elevation, normal z, score, binary score),
// top view with x (forward) up and y (left) to the left, and map.csv with every known
// cell of the processed submap (odom x, y, observed, elevation, normal z, score, binary). Throws std::runtime_error naming a file it cannot write.
void WritePerceptionOutputs(const PerceptionPipeline& pipeline, const std::string& dir);

}  // namespace stride::app
