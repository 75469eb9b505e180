// The video's camera: a free MuJoCo camera (mjCAMERA_FREE) whose look-at point follows
// the robot's base from one of the views of scenario::VideoView. Per frame the look-at
// point moves towards the base position (world, m) by a first-order low-pass,
//   lookat += (1 - exp(-period / kFollowTimeConstant)) (p_world_base - lookat),
// so the picture does not shake with the trot's bounce; it depends only on the states
// it is given at the frame times, so a lock-step run gives the same video every time.
//   follow: azimuth 35 deg, elevation -22 deg, 3.5 m (behind the robot, to its right)
//   side:   azimuth 90 deg (from -y, +x to the right), elevation -5 deg, 3.6 m; only x
//           tracks, y and z stay at the base's start
//   top:    elevation -90 deg, azimuth 90 deg (+x right, +y up in the image), 4.5 m
// Azimuth and elevation are MuJoCo's (mjvCamera): the camera looks along
// (cos el cos az, cos el sin az, sin el) at the look-at point from `distance` away.
#pragma once

#include <mujoco/mujoco.h>

#include <array>

#include "scenarios/parser/scenario.h"

namespace stride::sim {

inline constexpr double kFollowTimeConstant = 0.3;  // s

struct VideoViewGeometry {
  double azimuth_deg, elevation_deg, distance_m;
};

// The view's azimuth, elevation and distance (`options.distance_m` when given).
VideoViewGeometry ViewGeometry(const scenario::VideoOptions& options);

class VideoCamera {
 public:
  // Throws std::runtime_error if the model has no body "base".
  VideoCamera(const mjModel* model, const scenario::VideoOptions& options);

  // Puts the look-at point on the base of `data` (the first frame, or a jump).
  void Reset(const mjData* data);
  // Moves the look-at point one frame period towards the base of `data`.
  void Follow(const mjData* data);

  const mjvCamera& camera() const { return camera_; }
  mjvCamera* mutable_camera() { return &camera_; }
  const std::array<double, 3>& lookat() const { return lookat_; }

 private:
  std::array<double, 3> Target(const mjData* data) const;
  void Apply();

  scenario::VideoView view_;
  int base_body_ = -1;
  double gain_ = 1.0;  // per frame, of the low-pass
  std::array<double, 3> start_{};
  std::array<double, 3> lookat_{};
  mjvCamera camera_;
};

}  // namespace stride::sim
