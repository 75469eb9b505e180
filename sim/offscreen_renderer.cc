#include "sim/offscreen_renderer.h"

#include <GL/osmesa.h>

#include <cstdlib>
#include <cstring>
#include <stdexcept>
#include <string>

#include "terrain_scenes/terrain_look.h"

namespace stride::sim {

bool HasTerrainLook(const mjModel* model) {
  for (int g = 0; g < model->ngeom; ++g) {
    if (model->geom_group[g] == scenes::kLookGeomGroup) return true;
  }
  return false;
}

struct OffscreenRenderer::Gl {
  OSMesaContext context = nullptr;
  std::vector<std::uint8_t> buffer;
};

OffscreenRenderer::OffscreenRenderer(const mjModel* model, bool sensor) : gl_(std::make_unique<Gl>()) {
  // llvmpipe's render threads only compete with the physics and the controller on a
  // small machine; one thread is faster here (references.md). A user setting wins.
  setenv("LP_NUM_THREADS", "1", /*overwrite=*/0);
  width_ = model->vis.global.offwidth;
  height_ = model->vis.global.offheight;
  gl_->context = OSMesaCreateContextExt(OSMESA_RGBA, 24, 8, 0, nullptr);
  if (!gl_->context) throw std::runtime_error("OSMesa: cannot create a GL context");
  gl_->buffer.resize(static_cast<size_t>(width_) * height_ * 4);
  if (!OSMesaMakeCurrent(gl_->context, gl_->buffer.data(), GL_UNSIGNED_BYTE, width_, height_)) {
    OSMesaDestroyContext(gl_->context);
    throw std::runtime_error("OSMesa: cannot make the GL context current");
  }
  mjv_defaultScene(&scene_);
  mjv_defaultOption(&option_);
  // a camera of the robot sees what collides (the terrain's noise texture); the video
  // sees the terrain's look instead, when the scene has one (terrain_look.h)
  const bool look = !sensor && HasTerrainLook(model);
  for (int g = 0; g < mjNGROUP; ++g) option_.geomgroup[g] = 0;
  option_.geomgroup[scenes::kTerrainGeomGroup] = look ? 0 : 1;
  option_.geomgroup[1] = 1;  // the robot (models/anymal)
  option_.geomgroup[2] = 1;
  option_.geomgroup[scenes::kLookGeomGroup] = look ? 1 : 0;
  mjr_defaultContext(&context_);
  mjv_makeScene(model, &scene_, 2000);
  if (sensor) {
    scene_.flags[mjRND_SHADOW] = 0;
    scene_.flags[mjRND_REFLECTION] = 0;
    scene_.flags[mjRND_SKYBOX] = 0;
  }
  mjr_makeContext(model, &context_, mjFONTSCALE_100);
  mjr_setBuffer(mjFB_OFFSCREEN, &context_);
  if (context_.currentBuffer != mjFB_OFFSCREEN) {
    throw std::runtime_error("MuJoCo: offscreen framebuffer not available");
  }
  rgb_rows_.resize(static_cast<size_t>(width_) * height_ * 3);
  depth_rows_.resize(static_cast<size_t>(width_) * height_);
}

OffscreenRenderer::~OffscreenRenderer() {
  mjr_freeContext(&context_);
  mjv_freeScene(&scene_);
  OSMesaDestroyContext(gl_->context);
}

void OffscreenRenderer::Render(const mjModel* model, mjData* data, mjvCamera* camera, int width, int height,
                               std::uint8_t* rgb, float* depth, const std::function<void(mjvScene*)>& decorate) {
  if (width > width_ || height > height_) {
    throw std::runtime_error("render viewport " + std::to_string(width) + "x" + std::to_string(height) +
                             " exceeds the offscreen buffer " + std::to_string(width_) + "x" + std::to_string(height_));
  }
  // several renderers (video, depth camera) may share the process: use ours
  if (OSMesaGetCurrentContext() != gl_->context) {
    OSMesaMakeCurrent(gl_->context, gl_->buffer.data(), GL_UNSIGNED_BYTE, width_, height_);
  }
  const mjrRect viewport = {0, 0, width, height};
  mjv_updateScene(model, data, &option_, nullptr, camera, mjCAT_ALL, &scene_);
  if (decorate) decorate(&scene_);
  mjr_render(viewport, &scene_, &context_);
  mjr_readPixels(rgb ? rgb_rows_.data() : nullptr, depth ? depth_rows_.data() : nullptr, viewport, &context_);
  // GL rows come bottom-up: flip into top-first order
  for (int r = 0; r < height; ++r) {
    const int src = height - 1 - r;
    if (rgb) std::memcpy(rgb + r * width * 3, rgb_rows_.data() + src * width * 3, width * 3);
    if (depth) std::memcpy(depth + r * width, depth_rows_.data() + src * width, width * 4);
  }
}

}  // namespace stride::sim
