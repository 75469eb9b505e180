// The depth camera in its render thread (sim/depth_render_thread.h) gives the frames the
// in-loop camera gives for the same states, byte for byte, even when the world moves on
// (and renders its video in the main thread) while a frame renders.
#include "sim/depth_render_thread.h"

#include <gtest/gtest.h>

#include <cstring>

#include "render_test_util.h"
#include "sim/depth_camera.h"
#include "sim/offscreen_renderer.h"

namespace stride::sim {
namespace {

using testing::LoadedScene;

TEST(DepthRenderThread, FramesEqualTheInLoopCamerasByteForByte) {
  scenes::SceneParams step;
  step.type = scenes::TerrainType::kStep;
  step.step = {0.15, 1.2, 4.0, 3.0};
  const std::string dir = ::stride::testing::ScratchDir();
  const LoadedScene loop(step, dir + "/loop", scenes::VideoLook::kOn, -0.4);
  const LoadedScene threaded(step, dir + "/threaded", scenes::VideoLook::kOn, -0.4);
  ASSERT_NE(loop.m, nullptr);
  ASSERT_NE(threaded.m, nullptr);
  for (const auto model : {hal::DepthModel::kIdeal, hal::DepthModel::kStereoNoise}) {
    scenario::DepthCameraOptions options;
    options.model = model;
    options.latency_s = 0.04;
    DepthCamera camera(loop.m, options, 7);
    DepthRenderThread thread(threaded.m, options, 7);
    OffscreenRenderer video(threaded.m);  // a second GL context, in this thread
    mjvCamera free_camera;
    mjv_defaultCamera(&free_camera);
    std::vector<std::uint8_t> rgb(640 * 480 * 3);
    for (int frame = 0; frame < 3; ++frame) {
      // the robot walks 5 cm and turns a little between frames
      for (const LoadedScene* s : {&loop, &threaded}) {
        s->d->qpos[0] += 0.05;
        s->d->qpos[5] += 0.01;
        s->d->time += 1.0 / 15.0;
        mj_forward(s->m, s->d);
      }
      hal::DepthFrameHeader expected_header, header;
      std::vector<float> expected, pixels;
      camera.Capture(loop.m, loop.d, expected_header, expected);
      thread.Start(threaded.d);
      EXPECT_TRUE(thread.in_flight());
      // the world goes on while the frame renders: it must not see that
      const double x = threaded.d->qpos[0];
      threaded.d->qpos[0] += 0.3;
      mj_forward(threaded.m, threaded.d);
      video.Render(threaded.m, threaded.d, &free_camera, 640, 480, rgb.data(), nullptr);
      thread.Wait(header, pixels);
      EXPECT_FALSE(thread.in_flight());
      threaded.d->qpos[0] = x;
      mj_forward(threaded.m, threaded.d);
      ASSERT_EQ(pixels.size(), expected.size());
      EXPECT_EQ(std::memcmp(pixels.data(), expected.data(), pixels.size() * sizeof(float)), 0)
          << hal::ToString(model) << " frame " << frame;
      EXPECT_EQ(header.sequence, expected_header.sequence);
      EXPECT_EQ(header.stamp_ns, expected_header.stamp_ns);
      EXPECT_EQ(header.p_world_camera_truth, expected_header.p_world_camera_truth);
      int valid = 0;
      for (const float z : pixels) valid += z > 0.0f;
      EXPECT_GT(valid, static_cast<int>(pixels.size() / 2)) << "the camera sees the terrain";
    }
  }
}

TEST(DepthRenderThread, ACameraErrorReachesTheCaller) {
  scenes::SceneParams flat;
  const std::string dir = ::stride::testing::ScratchDir();
  const LoadedScene scene(flat, dir, scenes::VideoLook::kOff);
  ASSERT_NE(scene.m, nullptr);
  scenario::DepthCameraOptions options;
  options.width = 100000;  // larger than the offscreen buffer
  EXPECT_THROW(DepthRenderThread(scene.m, options, 1), std::runtime_error);
}

}  // namespace
}  // namespace stride::sim
