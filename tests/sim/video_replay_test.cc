// Filming a run again from its folder: a synthetic run (a generated scene, a sim_log.csv
// written by the simulator's own StateLog with the robot walking 1 m along x, and the
// controller's logs) gives one frame per 1/fps of logged time, follows the logged base,
// and leaves nothing behind when the folder is not a run.
#include "sim/video_replay.h"

#include <gtest/gtest.h>

#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <opencv2/videoio.hpp>

#include "render_test_util.h"
#include "sim/state_log.h"
#include "sim/video_overlay.h"

namespace stride::sim {
namespace {

// 2 s of states, 400 per second, the base moving from x = 0 to 1
std::string SyntheticRun(bool controller_logs) {
  const std::string dir = ::stride::testing::ScratchDir();
  scenes::SceneParams step;
  step.type = scenes::TerrainType::kStep;
  step.step = {0.15, 1.5, 4.0, 3.0};
  scenes::WriteScene(step, dir, ::stride::testing::SourcePath("models/anymal/anymal.xml"));
  {
    StateLog log(dir + "/sim_log.csv");
    hal::RobotState s;
    const std::array<double, 3> leg = {0.0, 0.5236, -0.7854};
    for (int j = 0; j < hal::kNumJoints; ++j) s.q[j] = (j / 3 < 2 ? 1 : -1) * leg[j % 3];
    for (int k = 1; k <= 800; ++k) {
      const double t = 0.0025 * k;
      s.truth.p_world_base = {0.5 * t, 0.0, 0.56};
      log.Append(t, s, LogExtras{});
    }
  }
  if (controller_logs) {
    std::ofstream(dir + "/controller_ticks.csv") << "t,LF_contact,RF_contact,LH_contact,RH_contact\n0.5,1,0,0,1\n";
  }
  return dir;
}

TEST(VideoReplay, OneFramePerPeriodOfLoggedTime) {
  const std::string dir = SyntheticRun(true);
  ReplayOptions options;
  options.video.fps = 10.0;
  const ReplayResult r = ReplayRun(dir, options);
  EXPECT_EQ(r.path, dir + "/video_overlay.mp4");
  EXPECT_TRUE(std::filesystem::exists(r.path));
  EXPECT_FALSE(std::filesystem::exists(r.path + ".partial.mp4"));
  EXPECT_TRUE(r.overlay_data);
  EXPECT_EQ(r.frames, 21);  // logged t = 0.0025 ... 2.0 at 10 fps: the frames due at 0, 0.1, ..., 2.0
}

TEST(VideoReplay, WithoutControllerLogsItFilmsTheRobotWhereTheLogPutsIt) {
  const std::string dir = SyntheticRun(false);
  ReplayOptions options;
  options.video.fps = 5.0;
  options.video.view = scenario::VideoView::kTop;
  options.out_path = dir + "/top.mp4";
  const ReplayResult r = ReplayRun(dir, options);
  EXPECT_FALSE(r.overlay_data);
  EXPECT_EQ(r.frames, 11);
  // the last frame, from above: the base (orange), which has walked 1 m, is in the middle
  cv::VideoCapture video(dir + "/top.mp4");
  ASSERT_TRUE(video.isOpened());
  cv::Mat frame, last;
  int decoded = 0;
  while (video.read(frame)) {
    last = frame.clone();
    ++decoded;
  }
  EXPECT_EQ(decoded, 11);
  ASSERT_FALSE(last.empty());
  const cv::Vec3b bgr = last.at<cv::Vec3b>(last.rows / 2, last.cols / 2);
  EXPECT_GT(bgr[2], bgr[0] + 60) << "red " << int(bgr[2]) << " blue " << int(bgr[0]);
}

// the first frame of `path` (BGR)
cv::Mat FirstFrame(const std::string& path) {
  cv::VideoCapture video(path);
  cv::Mat frame;
  if (video.isOpened()) video.read(frame);
  return frame;
}

// magenta pixels (the foothold swatch of the legend) in the top-left quarter of a frame
int MagentaInTopLeft(const cv::Mat& bgr) {
  int n = 0;
  for (int y = 0; y < bgr.rows / 2; ++y) {
    for (int x = 0; x < bgr.cols / 2; ++x) {
      const cv::Vec3b& p = bgr.at<cv::Vec3b>(y, x);
      n += std::abs(p[2] - 255.0 * kFootholdRgba[0]) < 50 && std::abs(p[1] - 255.0 * kFootholdRgba[1]) < 50 &&
           std::abs(p[0] - 255.0 * kFootholdRgba[2]) < 50;
    }
  }
  return n;
}

TEST(VideoReplay, TheLegendIsInTheFramesWhenThereAreMarkers) {
  ReplayOptions options;
  options.video.fps = 5.0;
  options.to_s = 0.2;
  const cv::Mat with = FirstFrame(ReplayRun(SyntheticRun(true), options).path);
  const cv::Mat without = FirstFrame(ReplayRun(SyntheticRun(false), options).path);
  ASSERT_FALSE(with.empty());
  ASSERT_FALSE(without.empty());
  EXPECT_GT(MagentaInTopLeft(with), 20) << "the legend's foothold swatch";
  EXPECT_EQ(MagentaInTopLeft(without), 0) << "no markers, no legend";
}

TEST(VideoReplay, NotARunFolderIsAnErrorNamingTheFile) {
  const std::string dir = ::stride::testing::ScratchDir();
  try {
    ReplayRun(dir, ReplayOptions{});
    FAIL() << "expected an error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("scene.xml: no such file"), std::string::npos) << e.what();
  }
  scenes::WriteScene(scenes::SceneParams{}, dir, ::stride::testing::SourcePath("models/anymal/anymal.xml"));
  try {
    ReplayRun(dir, ReplayOptions{});
    FAIL() << "expected an error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("sim_log.csv: no such file"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(std::filesystem::exists(dir + "/video_overlay.mp4"));
}

TEST(VideoReplay, FilmsOnlyTheTimeRangeAsked) {
  const std::string dir = SyntheticRun(false);
  ReplayOptions options;
  options.video.fps = 10.0;
  options.from_s = 0.5;
  options.to_s = 1.0;
  EXPECT_EQ(ReplayRun(dir, options).frames, 6);  // 0.5, 0.6, ..., 1.0
  options.from_s = 3.0;
  options.to_s = 4.0;
  EXPECT_THROW(ReplayRun(dir, options), std::runtime_error);  // the log ends at 2 s
}

// the command line: the run's own scenario gives the video options; bad input exits 2
TEST(VideoReplay, CommandLineWritesTheVideoOrExits2) {
  const std::string dir = SyntheticRun(true);
  std::ofstream(dir + "/scenario.yaml") << "seed: 1\nduration_s: 2\nscene: {type: flat}\ninitial: {keyframe: stand}\n"
                                           "criteria: {}\nvideo: {fps: 5, view: side}\n";
  const std::string bin = ::stride::testing::BinPath("stride-video");
  EXPECT_EQ(std::system((bin + " " + dir + " > " + dir + "/out.txt 2>&1").c_str()), 0);
  EXPECT_NE(::stride::testing::ReadFile(dir + "/out.txt").find("video_overlay.mp4: 11 frames"), std::string::npos)
      << ::stride::testing::ReadFile(dir + "/out.txt");
  EXPECT_EQ(WEXITSTATUS(std::system((bin + " " + dir + " --view front > /dev/null 2>&1").c_str())), 2);
  EXPECT_EQ(WEXITSTATUS(std::system((bin + " " + dir + "/nothing > /dev/null 2>&1").c_str())), 2);
  std::ofstream(dir + "/scenario.yaml", std::ios::trunc) << "seed: 1\nvideo: {view: front}\n";
  EXPECT_EQ(WEXITSTATUS(std::system((bin + " " + dir + " > " + dir + "/bad.txt 2>&1").c_str())), 2);
  EXPECT_NE(::stride::testing::ReadFile(dir + "/bad.txt").find("scenario.yaml"), std::string::npos);
}

}  // namespace
}  // namespace stride::sim
