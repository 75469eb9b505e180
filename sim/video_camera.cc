#include "sim/video_camera.h"

#include <cmath>
#include <stdexcept>

namespace stride::sim {

VideoViewGeometry ViewGeometry(const scenario::VideoOptions& options) {
  VideoViewGeometry g{};
  switch (options.view) {
    case scenario::VideoView::kFollow: g = {35.0, -22.0, 3.5}; break;
    case scenario::VideoView::kSide: g = {90.0, -5.0, 3.6}; break;
    case scenario::VideoView::kTop: g = {90.0, -90.0, 4.5}; break;
  }
  if (options.distance_m) g.distance_m = *options.distance_m;
  return g;
}

VideoCamera::VideoCamera(const mjModel* model, const scenario::VideoOptions& options)
    : view_(options.view), gain_(1.0 - std::exp(-1.0 / (options.fps * kFollowTimeConstant))) {
  base_body_ = mj_name2id(model, mjOBJ_BODY, "base");
  if (base_body_ < 0) throw std::runtime_error("video camera: the model has no body 'base' to follow");
  mjv_defaultCamera(&camera_);
  camera_.type = mjCAMERA_FREE;
  const VideoViewGeometry g = ViewGeometry(options);
  camera_.azimuth = g.azimuth_deg;
  camera_.elevation = g.elevation_deg;
  camera_.distance = g.distance_m;
}

std::array<double, 3> VideoCamera::Target(const mjData* data) const {
  const mjtNum* p = data->xpos + 3 * base_body_;
  if (view_ == scenario::VideoView::kSide) return {p[0], start_[1], start_[2]};
  return {p[0], p[1], p[2]};
}

void VideoCamera::Reset(const mjData* data) {
  const mjtNum* p = data->xpos + 3 * base_body_;
  start_ = {p[0], p[1], p[2]};
  lookat_ = Target(data);
  Apply();
}

void VideoCamera::Follow(const mjData* data) {
  const std::array<double, 3> target = Target(data);
  for (int i = 0; i < 3; ++i) lookat_[i] += gain_ * (target[i] - lookat_[i]);
  Apply();
}

void VideoCamera::Apply() {
  for (int i = 0; i < 3; ++i) camera_.lookat[i] = lookat_[i];
}

}  // namespace stride::sim
