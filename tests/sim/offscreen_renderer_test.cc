// The terrain's video look is invisible to the robot's cameras: with and without it
// the depth camera's frames (ideal depth, stereo noise, and SGBM on the rendered grey
// images) are the same bytes; the video renders the look when the scene has one and
// the colliding terrain when it has none.
#include "sim/offscreen_renderer.h"

#include <gtest/gtest.h>

#include <cstring>

#include "render_test_util.h"
#include "sim/depth_camera.h"

namespace stride::sim {
namespace {

using testing::LoadedScene;

std::vector<scenes::SceneParams> Scenes() {
  scenes::SceneParams step, stairs, rubble;
  step.type = scenes::TerrainType::kStep;
  step.step = {0.15, 1.2, 4.0, 3.0};
  stairs.type = scenes::TerrainType::kStairs;
  stairs.stairs = {4, 0.15, 0.30, 3.0, 1.2, 2.0};
  rubble.type = scenes::TerrainType::kRubble;
  rubble.rubble = {40, 0.6, 2.5, -1.0, 1.0, 0.1, 0.3, 0.02, 0.08};
  return {step, stairs, rubble};
}

// one scene written and loaded twice, with and without the video look, the robot 40 cm
// back from the origin: its cameras see the ground, the edges and the tops
struct LookOnAndOff {
  LookOnAndOff(const scenes::SceneParams& params, const std::string& dir)
      : on(params, dir + "/on", scenes::VideoLook::kOn, -0.4),
        off(params, dir + "/off", scenes::VideoLook::kOff, -0.4) {}
  bool Loaded() const { return on.m != nullptr && off.m != nullptr; }
  LoadedScene on, off;
};

TEST(OffscreenRenderer, DepthCameraFramesAreByteIdenticalWithAndWithoutTheLook) {
  for (const auto& params : Scenes()) {
    const LookOnAndOff pair(params, ::stride::testing::ScratchDir());
    ASSERT_TRUE(pair.Loaded());
    const LoadedScene &on = pair.on, &off = pair.off;
    ASSERT_TRUE(HasTerrainLook(on.m));
    ASSERT_FALSE(HasTerrainLook(off.m));
    for (const auto model : {hal::DepthModel::kIdeal, hal::DepthModel::kStereoNoise, hal::DepthModel::kSgbm}) {
      scenario::DepthCameraOptions options;
      options.model = model;
      DepthCamera camera_on(on.m, options, 7), camera_off(off.m, options, 7);
      hal::DepthFrameHeader header_on, header_off;
      std::vector<float> pixels_on, pixels_off;
      camera_on.Capture(on.m, on.d, header_on, pixels_on);
      camera_off.Capture(off.m, off.d, header_off, pixels_off);
      ASSERT_EQ(pixels_on.size(), pixels_off.size());
      EXPECT_EQ(std::memcmp(pixels_on.data(), pixels_off.data(), pixels_on.size() * sizeof(float)), 0)
          << scenes::TerrainKind(params) << " " << hal::ToString(model);
      int valid = 0;
      for (const float z : pixels_on) valid += z > 0.0f;
      EXPECT_GT(valid, static_cast<int>(pixels_on.size() / 2)) << "the camera sees the terrain";
    }
  }
}

TEST(OffscreenRenderer, SensorColourImagesAreByteIdenticalWithAndWithoutTheLook) {
  // what SGBM matches: the grey images of the noise-textured terrain
  for (const auto& params : Scenes()) {
    const LookOnAndOff pair(params, ::stride::testing::ScratchDir());
    ASSERT_TRUE(pair.Loaded());
    const LoadedScene &on = pair.on, &off = pair.off;
    OffscreenRenderer sensor_on(on.m, /*sensor=*/true), sensor_off(off.m, /*sensor=*/true);
    mjvCamera camera;
    mjv_defaultCamera(&camera);
    camera.type = mjCAMERA_FIXED;
    camera.fixedcamid = mj_name2id(on.m, mjOBJ_CAMERA, "depth_front");
    ASSERT_GE(camera.fixedcamid, 0);
    const int w = 424, h = 240;
    std::vector<std::uint8_t> rgb_on(3 * w * h), rgb_off(3 * w * h);
    std::vector<float> depth_on(w * h), depth_off(w * h);
    sensor_on.Render(on.m, on.d, &camera, w, h, rgb_on.data(), depth_on.data());
    sensor_off.Render(off.m, off.d, &camera, w, h, rgb_off.data(), depth_off.data());
    EXPECT_EQ(rgb_on, rgb_off) << scenes::TerrainKind(params);
    EXPECT_EQ(std::memcmp(depth_on.data(), depth_off.data(), depth_on.size() * sizeof(float)), 0);
  }
}

TEST(OffscreenRenderer, VideoShowsTheCollidingTerrainWhenTheSceneHasNoLook) {
  const std::string dir = ::stride::testing::ScratchDir();
  const LoadedScene off(Scenes()[0], dir, scenes::VideoLook::kOff);
  ASSERT_NE(off.m, nullptr);
  OffscreenRenderer video(off.m);
  mjvCamera camera;
  mjv_defaultCamera(&camera);
  camera.type = mjCAMERA_FREE;
  camera.lookat[0] = 2.0;  // on the step's top, 15 cm high
  camera.lookat[2] = 0.15;
  camera.elevation = -60;
  camera.distance = 3;
  const int w = 64, h = 48;
  std::vector<float> depth(w * h);
  video.Render(off.m, off.d, &camera, w, h, nullptr, depth.data());
  const double centre = testing::LinearDepth(off.m, depth[(h / 2) * w + w / 2]);
  EXPECT_NEAR(centre, 3.0, 0.05) << "the step is drawn";
}

}  // namespace
}  // namespace stride::sim
