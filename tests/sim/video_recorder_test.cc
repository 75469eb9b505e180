// The video shows the terrain: in a frame of a step scene the step's top, its riser and
// the ground in front of it have colours a viewer tells apart, and neighbouring stair
// treads differ. Where each surface lands in the image is computed from the camera's
// definition and the scene's parameters, and checked against the rendered depth at
// that pixel (so the colour is the one of that surface). The frames are left as PNG
// in the test's scratch folder for a person to look at.
#include "sim/video_recorder.h"

#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "render_test_util.h"
#include "terrain_scenes/terrain_look.h"

namespace stride::sim {
namespace {

using testing::ColourDistance;
using testing::LoadedScene;
using testing::Luminance;
using testing::MeanRgb;
using testing::Project;

constexpr int kWidth = 640, kHeight = 480;

scenes::SceneParams StepUp() {
  scenes::SceneParams p;
  p.type = scenes::TerrainType::kStep;
  p.step = {0.15, 1.5, 4.0, 3.0};
  return p;
}

scenes::SceneParams StairsUp() {
  scenes::SceneParams p;
  p.type = scenes::TerrainType::kStairs;
  p.stairs = {4, 0.15, 0.30, 3.0, 1.5, 2.0};
  return p;
}

void SavePng(const std::vector<std::uint8_t>& rgb, const std::string& path) {
  const cv::Mat image(kHeight, kWidth, CV_8UC3, const_cast<std::uint8_t*>(rgb.data()));
  cv::Mat bgr;
  cv::cvtColor(image, bgr, cv::COLOR_RGB2BGR);
  cv::imwrite(path, bgr);
}

// One recorded frame with the depth of the same view, and what a world point shows in it.
class Frame {
 public:
  Frame(const LoadedScene& scene, const std::string& dir, const scenario::VideoOptions& options)
      : scene_(scene), recorder_(scene.m, scene.d, dir + "/video.mp4", options) {
    recorder_.Capture(scene.m, scene.d);
    recorder_.Finish();
    OffscreenRenderer renderer(scene.m);
    mjvCamera camera = recorder_.camera().camera();
    renderer.Render(scene.m, scene.d, &camera, kWidth, kHeight, nullptr, depth_.data());
    SavePng(recorder_.last_frame_rgb(), dir + "/frame.png");
  }

  // the mean colour around the pixel of `p_world`, after checking that the rendered
  // surface there is the one at `p_world` (depth within 1 cm)
  std::array<double, 3> ColourAt(const std::array<double, 3>& p_world) {
    const testing::Projection px = Project(scene_.m, recorder_.camera().camera(), kWidth, kHeight, p_world);
    EXPECT_GT(px.u, 2);
    EXPECT_LT(px.u, kWidth - 3);
    EXPECT_GT(px.v, 2);
    EXPECT_LT(px.v, kHeight - 3);
    const int u = static_cast<int>(px.u), v = static_cast<int>(px.v);
    const double rendered = testing::LinearDepth(scene_.m, depth_[static_cast<size_t>(v) * kWidth + u]);
    EXPECT_NEAR(rendered, px.depth, 0.01)
        << "point " << p_world[0] << " " << p_world[1] << " " << p_world[2] << " at pixel " << u << " " << v;
    return MeanRgb(recorder_.last_frame_rgb(), kWidth, px);
  }

 private:
  const LoadedScene& scene_;
  VideoRecorder recorder_;
  std::vector<float> depth_ = std::vector<float>(static_cast<size_t>(kWidth) * kHeight);
};

TEST(VideoRecorder, StepTopRiserAndGroundHaveDistinctColours) {
  const std::string dir = ::stride::testing::ScratchDir();
  const LoadedScene scene(StepUp(), dir, scenes::VideoLook::kOn);
  ASSERT_NE(scene.m, nullptr);
  Frame frame(scene, dir, scenario::VideoOptions{});  // the default view: follow
  // the edge is at x = 1.5 from y = -2 to 2, 15 cm high; the camera looks from behind-right
  const auto ground = frame.ColourAt({1.0, -0.8, 0.0});
  const auto top = frame.ColourAt({2.2, -0.8, 0.15});
  const auto riser = frame.ColourAt({1.5 - scenes::kEdgeStripThickness, -0.8, 0.06});
  EXPECT_GT(ColourDistance(top, ground), 60.0) << "top " << top[0] << " " << top[1] << " " << top[2] << ", ground "
                                               << ground[0] << " " << ground[1] << " " << ground[2];
  EXPECT_GT(top[2], top[0] + 40.0) << "the step is tinted blue, the ground grey";
  EXPECT_LT(std::abs(ground[0] - ground[2]), 30.0);
  EXPECT_LT(Luminance(riser), Luminance(top) - 40.0) << "the riser is darker than the tread";
  EXPECT_GT(ColourDistance(riser, ground), 60.0);
}

TEST(VideoRecorder, WithoutTheLookStepAndGroundLookAlike) {
  // what the video looked like before the look: both carry the grey noise texture
  const std::string dir = ::stride::testing::ScratchDir();
  const LoadedScene scene(StepUp(), dir, scenes::VideoLook::kOff);
  ASSERT_NE(scene.m, nullptr);
  Frame frame(scene, dir, scenario::VideoOptions{});
  const auto ground = frame.ColourAt({1.0, -0.8, 0.0});
  const auto top = frame.ColourAt({2.2, -0.8, 0.15});
  EXPECT_LT(std::abs(top[0] - top[2]), 40.0);
  EXPECT_LT(std::abs(ground[0] - ground[2]), 40.0);
}

TEST(VideoRecorder, NeighbouringStairTreadsDiffer) {
  const std::string dir = ::stride::testing::ScratchDir();
  const LoadedScene scene(StairsUp(), dir, scenes::VideoLook::kOn);
  ASSERT_NE(scene.m, nullptr);
  Frame frame(scene, dir, scenario::VideoOptions{});
  std::array<double, 3> previous{};
  for (int i = 0; i < 4; ++i) {
    // the middle of tread i (edge at 1.5 + 0.3 i, top at 0.15 (i + 1)), past the nosing
    const auto tread = frame.ColourAt({1.5 + 0.3 * i + 0.17, -0.8, 0.15 * (i + 1)});
    if (i > 0) {
      EXPECT_GT(ColourDistance(tread, previous), 20.0) << "treads " << i - 1 << " and " << i;
    }
    previous = tread;
  }
}

TEST(VideoRecorder, SameStateGivesTheSameFrame) {
  const std::string dir = ::stride::testing::ScratchDir();
  const LoadedScene scene(StairsUp(), dir, scenes::VideoLook::kOn, 0.5, 0.1);
  ASSERT_NE(scene.m, nullptr);
  scenario::VideoOptions options;
  options.view = scenario::VideoView::kSide;
  VideoRecorder a(scene.m, scene.d, dir + "/a.mp4", options);
  VideoRecorder b(scene.m, scene.d, dir + "/b.mp4", options);
  a.Capture(scene.m, scene.d);
  b.Capture(scene.m, scene.d);
  EXPECT_EQ(a.last_frame_rgb(), b.last_frame_rgb());
  a.Finish();
  b.Finish();
}

}  // namespace
}  // namespace stride::sim
