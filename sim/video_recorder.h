// Offscreen video of a camera that follows the robot, written as MP4 (OpenCV
// VideoWriter, MPEG-4 Part 2). Frames are taken at `fps` in simulated time. The
// file is written under a temporary name and renamed by Finish(), so an aborted run
// leaves no half-written video behind under the final name.
#pragma once

#include <opencv2/videoio.hpp>
#include <string>
#include <vector>

#include "sim/offscreen_renderer.h"

namespace stride::sim {

class VideoRecorder {
 public:
  // Renders one warm-up frame of `data` (not recorded).
  VideoRecorder(const mjModel* model, mjData* data, const std::string& path, int width,
                int height, double fps);
  // Renders a frame when the simulated time has reached the next frame time.
  void MaybeCapture(const mjModel* model, mjData* data);
  // Renders one frame now (used by the benchmark).
  void Capture(const mjModel* model, mjData* data);
  void Finish();  // closes and renames to the final path
  int frames() const { return frames_; }

 private:
  OffscreenRenderer renderer_;
  cv::VideoWriter writer_;
  mjvCamera camera_;
  std::string path_, temp_path_;
  int width_, height_;
  double period_s_;
  double next_frame_s_ = 0.0;
  int frames_ = 0;
  std::vector<std::uint8_t> rgb_;
  cv::Mat bgr_;
};

}  // namespace stride::sim
