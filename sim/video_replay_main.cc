// stride-video: films a finished run again from its folder with what the controller
// thought drawn in (sim/video_replay.h, sim/video_overlay.h).
//   stride-video RUN_DIR [--view follow|side|top] [--distance M] [--no-overlay] [--out FILE]
//                [--from S] [--to S]
// The size, rate and view default to the run's scenario (RUN_DIR/scenario.yaml,
// `video:`). Writes RUN_DIR/video_overlay.mp4 (or FILE). Exits 0 when written, 2 for bad
// input (not a run folder, a bad option or file: the message names it), 1 otherwise.
#include <mujoco/mujoco.h>

#include <CLI/CLI.hpp>
#include <cstdio>
#include <exception>
#include <filesystem>

#include "config/strict_yaml.h"
#include "sim/video_replay.h"

namespace {

void MujocoWarning(const char* message) { std::fprintf(stderr, "stride-video: MuJoCo warning: %s\n", message); }

}  // namespace

int main(int argc, char** argv) {
  mju_user_warning = MujocoWarning;
  CLI::App app{
      "stride-video: film a finished run again with the controller's footholds, support polygon and "
      "contact estimate drawn in"};
  std::string run_dir, view, out;
  double distance = 0.0;
  bool no_overlay = false;
  app.add_option("run_dir", run_dir, "a run folder of stride run (results/<scenario>/<run>)")->required();
  app.add_option("--view", view, "camera: follow, side or top (default: the scenario's video.view)")
      ->check(CLI::IsMember({"follow", "side", "top"}));
  app.add_option("--distance", distance, "camera distance, m (default: the view's)")->check(CLI::Range(0.5, 20.0));
  app.add_flag("--no-overlay", no_overlay, "the robot and the terrain only");
  app.add_option("--out", out, "output MP4 (default RUN_DIR/video_overlay.mp4)");
  double from_s = 0.0, to_s = 1e300;
  app.add_option("--from", from_s, "film from this simulated time on, s")->check(CLI::NonNegativeNumber);
  app.add_option("--to", to_s, "film up to this simulated time, s")->check(CLI::NonNegativeNumber);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;  // --help, or a bad option: bad input
  }

  stride::sim::ReplayOptions options;
  const std::string scenario = run_dir + "/scenario.yaml";
  if (!std::filesystem::exists(run_dir + "/sim_log.csv") || !std::filesystem::exists(scenario)) {
    std::fprintf(stderr, "stride-video: %s is not a run folder (no sim_log.csv or scenario.yaml)\n", run_dir.c_str());
    return 2;
  }
  try {
    options.video = stride::scenario::LoadScenario(scenario).video;
  } catch (const stride::config::ConfigError& e) {
    std::fprintf(stderr, "stride-video: %s\n", e.what());
    return 2;
  }
  if (view == "follow") options.video.view = stride::scenario::VideoView::kFollow;
  if (view == "side") options.video.view = stride::scenario::VideoView::kSide;
  if (view == "top") options.video.view = stride::scenario::VideoView::kTop;
  if (distance > 0.0) options.video.distance_m = distance;
  options.overlay = !no_overlay;
  options.out_path = out;
  if (to_s < from_s) {
    std::fprintf(stderr, "stride-video: --to %g is before --from %g\n", to_s, from_s);
    return 2;
  }
  options.from_s = from_s;
  options.to_s = to_s;
  try {
    const stride::sim::ReplayResult r = stride::sim::ReplayRun(run_dir, options);
    std::printf("%s: %d frames%s\n", r.path.c_str(), r.frames,
                options.overlay && !r.overlay_data ? " (the run has no controller logs to draw)" : "");
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "stride-video: %s\n", e.what());
    return 1;
  }
}
