// Films a finished run again from its folder, with what the controller thought: the
// scene it ran in (scene.xml), the robot put into each pose of sim_log.csv (base pose
// and joint angles per control period; nothing is simulated again) and, with
// `overlay`, the markers of video_overlay.h from the controller's logs. The camera and
// the terrain look are those of the run's video (video_camera.h, terrain_look.h).
// Written like the run's own video: under a temporary name, renamed when complete.
// Not real-time code.
#pragma once

#include <string>

#include "scenarios/parser/scenario.h"

namespace stride::sim {

struct ReplayOptions {
  scenario::VideoOptions video;  // its size must fit the scene's offscreen buffer
  bool overlay = true;
  std::string out_path;  // empty: <run_dir>/video_overlay.mp4
  double from_s = 0.0;   // s of logged time: film [from_s, to_s] only
  double to_s = 1e300;
};

struct ReplayResult {
  std::string path;
  int frames = 0;
  bool overlay_data = false;  // the run had controller logs to draw
};

// Throws std::runtime_error naming the file for a missing or malformed scene.xml or
// sim_log.csv, or a malformed controller log.
ReplayResult ReplayRun(const std::string& run_dir, const ReplayOptions& options);

}  // namespace stride::sim
