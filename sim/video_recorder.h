// Offscreen video of a camera that follows the robot (video_camera.h: the scenario's
// `video.view`), written as MP4 (OpenCV VideoWriter, MPEG-4 Part 2). Frames are taken
// at `fps` in simulated time. The terrain shows its video look (terrain_look.h). The
// file is written under a temporary name and renamed by Finish(), so an aborted run
// leaves no half-written video behind under the final name.
#pragma once

#include <cstdint>
#include <functional>
#include <opencv2/videoio.hpp>
#include <string>
#include <vector>

#include "scenarios/parser/scenario.h"
#include "sim/offscreen_renderer.h"
#include "sim/video_camera.h"

namespace stride::sim {

class VideoRecorder {
 public:
  // Puts the camera on the base of `data` and renders one warm-up frame (not recorded).
  // `options` size must fit the scene's offscreen buffer.
  VideoRecorder(const mjModel* model, mjData* data, const std::string& path, const scenario::VideoOptions& options);
  // Renders a frame when the simulated time has reached the next frame time.
  void MaybeCapture(const mjModel* model, mjData* data);
  bool FrameDue(double t) const { return t + 1e-9 >= next_frame_s_; }
  // The first frame is due at `t` (default 0), the next ones every 1 / fps after it.
  void set_first_frame_time(double t) { next_frame_s_ = t; }
  // Called for every frame after the scene is updated: may add markers (video_overlay.h).
  void set_decoration(std::function<void(const mjData*, mjvScene*)> decorate) { decorate_ = std::move(decorate); }
  // Called for every frame after it is rendered, before it is written: may draw into it
  // (RGB, width x height x 3 bytes, top row first; e.g. the legend of video_overlay.h).
  void set_annotation(std::function<void(std::uint8_t* rgb, int width, int height)> annotate) {
    annotate_ = std::move(annotate);
  }
  // Renders one frame now (used by the benchmark).
  void Capture(const mjModel* model, mjData* data);
  void Finish();  // closes and renames to the final path
  int frames() const { return frames_; }
  // The last frame rendered: width x height x 3 bytes (RGB), top row first.
  const std::vector<std::uint8_t>& last_frame_rgb() const { return rgb_; }
  const VideoCamera& camera() const { return camera_; }

 private:
  OffscreenRenderer renderer_;
  VideoCamera camera_;
  cv::VideoWriter writer_;
  std::string path_, temp_path_;
  int width_, height_;
  double period_s_;
  double next_frame_s_ = 0.0;
  int frames_ = 0;
  std::vector<std::uint8_t> rgb_;
  cv::Mat bgr_;
  std::function<void(const mjData*, mjvScene*)> decorate_;
  std::function<void(std::uint8_t*, int, int)> annotate_;
};

}  // namespace stride::sim
