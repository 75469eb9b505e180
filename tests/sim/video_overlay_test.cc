// The overlay's markers: where they are in the scene (from the state given), that they
// are decoration only, and that a rendered frame shows a planned foothold where its
// position projects into the picture; the legend of their colours drawn into a frame.
#include "sim/video_overlay.h"

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdint>
#include <vector>

#include "render_test_util.h"
#include "sim/offscreen_renderer.h"
#include "sim/video_camera.h"

namespace stride::sim {
namespace {

using testing::LoadedScene;

OverlayState Trot() {
  OverlayState s;
  s.foothold[1] = {{0.75, -0.30, 0.03}};
  s.foothold[2] = {{-0.05, 0.30, 0.03}};
  s.support_stance = {true, false, false, true};
  s.support_foot[0] = {0.38, 0.30, 0.03};
  s.support_foot[3] = {-0.38, -0.30, 0.03};
  s.contact = {ContactEstimate::kContact, ContactEstimate::kNoContact, ContactEstimate::kUnknown,
               ContactEstimate::kContact};
  return s;
}

// a flat scene with the robot standing, its feet, and a MuJoCo scene to add markers to
class VideoOverlayScene : public ::testing::Test {
 protected:
  VideoOverlayScene() : scene(scenes::SceneParams{}, ::stride::testing::ScratchDir(), scenes::VideoLook::kOn) {
    mjv_defaultScene(&vs);
    if (scene.m == nullptr) return;
    feet = FindFootGeoms(scene.m);
    mjv_makeScene(scene.m, &vs, 100);
  }
  ~VideoOverlayScene() override { mjv_freeScene(&vs); }
  void SetUp() override { ASSERT_NE(scene.m, nullptr); }

  LoadedScene scene;
  FootGeoms feet;
  mjvScene vs;
};

TEST_F(VideoOverlayScene, MarkersAreWhereTheStateSays) {
  ASSERT_EQ(AddOverlay(Trot(), feet, scene.d, &vs), 2 + 1 + 3);  // 2 footholds, 1 bar, 3 known contacts
  // footholds: discs under the foot centres
  EXPECT_EQ(vs.geoms[0].type, mjGEOM_CYLINDER);
  EXPECT_FLOAT_EQ(vs.geoms[0].pos[0], 0.75f);
  EXPECT_FLOAT_EQ(vs.geoms[0].pos[1], -0.30f);
  EXPECT_NEAR(vs.geoms[0].pos[2], 0.03 - feet.radius, 0.01);
  EXPECT_FLOAT_EQ(vs.geoms[1].pos[0], -0.05f);
  // the bar between the two stance feet: centred between them, as long as their distance
  EXPECT_EQ(vs.geoms[2].type, mjGEOM_CAPSULE);
  EXPECT_NEAR(vs.geoms[2].pos[0], 0.0, 1e-6);
  EXPECT_NEAR(vs.geoms[2].pos[1], 0.0, 1e-6);
  EXPECT_NEAR(2 * vs.geoms[2].size[2], std::hypot(0.76, 0.60), 1e-5);
  // contact balls at LF (green), RF (red), RH (green)
  const int lf = mj_name2id(scene.m, mjOBJ_GEOM, "LF_foot");
  EXPECT_EQ(vs.geoms[3].type, mjGEOM_SPHERE);
  EXPECT_FLOAT_EQ(vs.geoms[3].pos[0], static_cast<float>(scene.d->geom_xpos[3 * lf]));
  EXPECT_FLOAT_EQ(vs.geoms[3].rgba[1], kContactRgba[1]);
  EXPECT_FLOAT_EQ(vs.geoms[4].rgba[0], kNoContactRgba[0]);
  for (int i = 0; i < vs.ngeom; ++i) EXPECT_EQ(vs.geoms[i].category, mjCAT_DECOR);
}

TEST_F(VideoOverlayScene, SupportPolygonClosesForThreeAndFourFeet) {
  OverlayState s;
  s.support_stance = {true, true, true, false};
  EXPECT_EQ(AddOverlay(s, feet, scene.d, &vs), 3);
  vs.ngeom = 0;
  s.support_stance = {true, true, true, true};
  EXPECT_EQ(AddOverlay(s, feet, scene.d, &vs), 4);
  vs.ngeom = 0;
  s.support_stance = {true, false, false, false};
  EXPECT_EQ(AddOverlay(s, feet, scene.d, &vs), 0);
  // a full scene takes what fits
  vs.ngeom = vs.maxgeom - 1;
  s.support_stance = {true, true, true, true};
  EXPECT_EQ(AddOverlay(s, feet, scene.d, &vs), 1);
}

TEST(VideoOverlay, RenderedFootholdIsMagentaWhereItProjects) {
  const LoadedScene scene(scenes::SceneParams{}, ::stride::testing::ScratchDir(), scenes::VideoLook::kOn);
  ASSERT_NE(scene.m, nullptr);
  const FootGeoms feet = FindFootGeoms(scene.m);
  scenario::VideoOptions options;
  options.view = scenario::VideoView::kTop;
  VideoCamera camera(scene.m, options);
  camera.Reset(scene.d);
  OffscreenRenderer renderer(scene.m);
  const int w = 640, h = 480;
  std::vector<std::uint8_t> rgb(static_cast<size_t>(w) * h * 3);
  OverlayState s;
  s.foothold[1] = {{0.9, -0.6, feet.radius}};  // on the ground, clear of the robot
  renderer.Render(scene.m, scene.d, camera.mutable_camera(), w, h, rgb.data(), nullptr,
                  [&](mjvScene* vs) { AddOverlay(s, feet, scene.d, vs); });
  const auto at = testing::Project(scene.m, camera.camera(), w, h, {0.9, -0.6, 0.004});
  const auto colour = testing::MeanRgb(rgb, w, at);
  EXPECT_GT(colour[0], colour[1] + 80) << colour[0] << " " << colour[1] << " " << colour[2];
  EXPECT_GT(colour[2], colour[1] + 80);
  // without the marker the ground there is grey
  renderer.Render(scene.m, scene.d, camera.mutable_camera(), w, h, rgb.data(), nullptr);
  const auto ground = testing::MeanRgb(rgb, w, at);
  EXPECT_LT(std::abs(ground[0] - ground[1]), 20.0);
}

// pixels of `rgb` inside `box` within `tolerance` (per channel) of the colour `rgba`
int CountNear(const std::vector<std::uint8_t>& rgb, int width, const LegendBox& box, const float rgba[4],
              int tolerance) {
  int n = 0;
  for (int y = box.y; y < box.y + box.height; ++y) {
    for (int x = box.x; x < box.x + box.width; ++x) {
      bool near = true;
      for (int c = 0; c < 3; ++c) {
        near = near && std::abs(rgb[3 * (static_cast<size_t>(y) * width + x) + c] - 255.0f * rgba[c]) <= tolerance;
      }
      n += near;
    }
  }
  return n;
}

TEST(VideoOverlay, LegendShowsEveryMarkerColourAndTextOnADarkenedPanelOnly) {
  constexpr float kWhite[4] = {1.0f, 1.0f, 1.0f, 1.0f};
  for (const auto [width, height] : {std::array{320, 240}, std::array{640, 480}, std::array{1280, 720}}) {
    std::vector<std::uint8_t> rgb(3 * static_cast<size_t>(width) * height, 128);
    const LegendBox box = DrawOverlayLegend(rgb.data(), width, height);
    SCOPED_TRACE(std::to_string(width) + "x" + std::to_string(height));
    ASSERT_GT(box.width, 0);
    ASSERT_LE(box.x + box.width, width);
    ASSERT_LE(box.y + box.height, height);
    // four rows of at least 14 pixels, growing with the frame; in the top-left quarter
    EXPECT_GE(box.height, 4 * std::max(14, height / 22));
    EXPECT_LT(box.x + box.width, width * 3 / 4);
    EXPECT_LT(box.y + box.height, height / 2);
    int changed_outside = 0, dark_inside = 0;
    for (int y = 0; y < height; ++y) {
      for (int x = 0; x < width; ++x) {
        const std::uint8_t v = rgb[3 * (static_cast<size_t>(y) * width + x)];
        const bool inside = x >= box.x && x < box.x + box.width && y >= box.y && y < box.y + box.height;
        if (!inside) changed_outside += v != 128;
        if (inside) dark_inside += v < 64;
      }
    }
    EXPECT_EQ(changed_outside, 0);
    EXPECT_GT(dark_inside, box.width * box.height / 2) << "the panel is darkened";
    // each marker's colour as a swatch of some area, and white text
    const int row = std::max(14, height / 22);
    for (const float* rgba : {kFootholdRgba, kSupportRgba, kContactRgba, kNoContactRgba}) {
      EXPECT_GT(CountNear(rgb, width, box, rgba, 20), row * row / 12)
          << "colour " << rgba[0] << " " << rgba[1] << " " << rgba[2];
    }
    EXPECT_GT(CountNear(rgb, width, box, kWhite, 30), 4 * row) << "the labels";
  }
}

}  // namespace
}  // namespace stride::sim
