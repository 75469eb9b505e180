// The video camera's views: each puts the robot's base in the middle of the picture
// (the pixel there shows the base's orange, rendered), follows the base as it moves
// (and only along x in the side view), and top shows +x to the right.
#include "sim/video_camera.h"

#include <gtest/gtest.h>

#include "render_test_util.h"
#include "sim/offscreen_renderer.h"

namespace stride::sim {
namespace {

using testing::LoadedScene;

constexpr int kWidth = 640, kHeight = 480;

scenario::VideoOptions View(scenario::VideoView view) {
  scenario::VideoOptions o;
  o.view = view;
  return o;
}

void MoveBase(const LoadedScene& s, double dx, double dy, double dz) {
  s.d->qpos[0] += dx;
  s.d->qpos[1] += dy;
  s.d->qpos[2] += dz;
  mj_forward(s.m, s.d);
}

const double* Base(const LoadedScene& s) { return s.d->xpos + 3 * mj_name2id(s.m, mjOBJ_BODY, "base"); }

TEST(VideoCamera, EveryViewShowsTheBaseInTheMiddle) {
  const LoadedScene scene(scenes::SceneParams{}, ::stride::testing::ScratchDir(), scenes::VideoLook::kOn, 2.0, 0.3);
  ASSERT_NE(scene.m, nullptr);
  OffscreenRenderer renderer(scene.m);
  std::vector<std::uint8_t> rgb(static_cast<size_t>(kWidth) * kHeight * 3);
  for (const auto view : {scenario::VideoView::kFollow, scenario::VideoView::kSide, scenario::VideoView::kTop}) {
    VideoCamera camera(scene.m, View(view));
    camera.Reset(scene.d);
    renderer.Render(scene.m, scene.d, camera.mutable_camera(), kWidth, kHeight, rgb.data(), nullptr);
    const auto centre = testing::MeanRgb(rgb, kWidth, {0.5 * kWidth, 0.5 * kHeight, 0});
    // the base is orange (0.85, 0.45, 0.1): red well above blue
    EXPECT_GT(centre[0], centre[2] + 60.0)
        << scenario::ToString(view) << ": " << centre[0] << " " << centre[1] << " " << centre[2];
    EXPECT_GT(centre[0], centre[1]) << scenario::ToString(view);
  }
}

TEST(VideoCamera, TopViewHasXToTheRight) {
  // a step up from x = 1.5 on: blue on the right of the picture, the grey ground on the left
  scenes::SceneParams step;
  step.type = scenes::TerrainType::kStep;
  step.step = {0.15, 1.5, 4.0, 3.0};
  const LoadedScene scene(step, ::stride::testing::ScratchDir(), scenes::VideoLook::kOn);
  ASSERT_NE(scene.m, nullptr);
  VideoCamera camera(scene.m, View(scenario::VideoView::kTop));
  camera.Reset(scene.d);
  OffscreenRenderer renderer(scene.m);
  std::vector<std::uint8_t> rgb(static_cast<size_t>(kWidth) * kHeight * 3);
  renderer.Render(scene.m, scene.d, camera.mutable_camera(), kWidth, kHeight, rgb.data(), nullptr);
  const auto right = testing::MeanRgb(rgb, kWidth, {kWidth - 30.0, 0.5 * kHeight, 0});
  const auto left = testing::MeanRgb(rgb, kWidth, {30.0, 0.5 * kHeight, 0});
  EXPECT_GT(right[2], right[0] + 40.0) << right[0] << " " << right[1] << " " << right[2];
  EXPECT_LT(std::abs(left[2] - left[0]), 30.0) << left[0] << " " << left[1] << " " << left[2];
  // and +y up in the picture
  const auto p_left = testing::Project(scene.m, camera.camera(), kWidth, kHeight, {0.0, 1.0, 0.0});
  EXPECT_LT(p_left.v, 0.5 * kHeight - 50);
  EXPECT_NEAR(p_left.u, 0.5 * kWidth, 1.0);
}

TEST(VideoCamera, FollowCatchesUpWithTheBase) {
  const LoadedScene scene(scenes::SceneParams{}, ::stride::testing::ScratchDir(), scenes::VideoLook::kOn);
  ASSERT_NE(scene.m, nullptr);
  VideoCamera camera(scene.m, View(scenario::VideoView::kFollow));  // 30 fps
  camera.Reset(scene.d);
  MoveBase(scene, 1.0, -0.5, 0.3);
  camera.Follow(scene.d);
  // one frame later it has moved towards the base, smoothly (not all the way)
  EXPECT_GT(camera.lookat()[0], 0.05);
  EXPECT_LT(camera.lookat()[0], 0.5);
  for (int frame = 1; frame < 90; ++frame) camera.Follow(scene.d);  // 3 s
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(camera.lookat()[i], Base(scene)[i], 1e-3) << i;
}

TEST(VideoCamera, SideViewTracksOnlyX) {
  const LoadedScene scene(scenes::SceneParams{}, ::stride::testing::ScratchDir(), scenes::VideoLook::kOn);
  ASSERT_NE(scene.m, nullptr);
  VideoCamera camera(scene.m, View(scenario::VideoView::kSide));
  camera.Reset(scene.d);
  const double y0 = Base(scene)[1], z0 = Base(scene)[2];
  MoveBase(scene, 2.0, 0.4, 0.6);                                   // walked up a flight of stairs
  for (int frame = 0; frame < 90; ++frame) camera.Follow(scene.d);  // 3 s
  EXPECT_NEAR(camera.lookat()[0], Base(scene)[0], 1e-3);
  EXPECT_EQ(camera.lookat()[1], y0);
  EXPECT_EQ(camera.lookat()[2], z0);
  EXPECT_EQ(camera.camera().type, mjCAMERA_FREE);
}

TEST(VideoCamera, DistanceOptionOverridesTheView) {
  scenario::VideoOptions o = View(scenario::VideoView::kTop);
  EXPECT_EQ(ViewGeometry(o).elevation_deg, -90.0);
  o.distance_m = 7.5;
  EXPECT_EQ(ViewGeometry(o).distance_m, 7.5);
}

}  // namespace
}  // namespace stride::sim
