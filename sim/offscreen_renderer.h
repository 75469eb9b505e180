// Offscreen MuJoCo rendering on the CPU: an OSMesa GL context, MuJoCo's render
// context on its offscreen framebuffer, and read-back of colour and depth.
// The framebuffer size is the scene's `visual/global offwidth x offheight`; every
// viewport rendered must fit inside it. Not real-time safe (it is the simulator's).
#pragma once

#include <mujoco/mujoco.h>

#include <cstdint>
#include <functional>
#include <memory>
#include <vector>

namespace stride::sim {

// True when the model has geoms of the terrain's video look (scenes::kLookGeomGroup).
bool HasTerrainLook(const mjModel* model);

class OffscreenRenderer {
 public:
  // Throws std::runtime_error if OSMesa or MuJoCo's GL context cannot be made.
  // `sensor` renders for a simulated camera: no shadows, reflections or skybox (a real
  // depth sensor sees none of them, and they cost time) and geom groups 0-2: the
  // terrain that collides, with its noise texture, and the robot. Otherwise (the
  // video) groups 1-3: the robot and the terrain's video look (terrain_look.h) in place
  // of the colliding terrain; groups 0-2 when the scene has no look.
  explicit OffscreenRenderer(const mjModel* model, bool sensor = false);
  ~OffscreenRenderer();
  OffscreenRenderer(const OffscreenRenderer&) = delete;
  OffscreenRenderer& operator=(const OffscreenRenderer&) = delete;

  // Renders `camera` into a width x height viewport. `rgb` (3 bytes per pixel) and
  // `depth` (raw [0,1] GL depth) are filled top row first when non-null. `decorate`,
  // when given, may add geoms (markers) to the scene before it is drawn.
  void Render(const mjModel* model, mjData* data, mjvCamera* camera, int width, int height, std::uint8_t* rgb,
              float* depth, const std::function<void(mjvScene*)>& decorate = nullptr);

  int max_width() const { return width_; }
  int max_height() const { return height_; }

 private:
  struct Gl;
  std::unique_ptr<Gl> gl_;
  mjvScene scene_;
  mjvOption option_;
  mjrContext context_;
  int width_ = 0, height_ = 0;
  std::vector<std::uint8_t> rgb_rows_;
  std::vector<float> depth_rows_;
};

}  // namespace stride::sim
