// Markers of what the controller thought (video_overlay_log.h), added to a MuJoCo scene
// after mjv_updateScene and before mjr_render (decoration geoms: drawn, never simulated):
//   planned footholds:    a magenta disc on the ground under each leg's next touch-down
//   support polygon:      cyan bars between the stance feet of the plan's current phase
//                         (a bar for two feet, a triangle or quadrilateral for more)
//   estimated contact:    a translucent ball around each foot, green for contact, red
//                         for none (no ball while the estimate is unknown)
#pragma once

#include <mujoco/mujoco.h>

#include <array>

#include "sim/video_overlay_log.h"

namespace stride::sim {

inline constexpr float kFootholdRgba[4] = {0.95f, 0.15f, 0.85f, 0.9f};
inline constexpr float kSupportRgba[4] = {0.1f, 0.85f, 0.95f, 0.9f};
inline constexpr float kContactRgba[4] = {0.1f, 0.9f, 0.2f, 0.45f};
inline constexpr float kNoContactRgba[4] = {0.95f, 0.15f, 0.1f, 0.45f};
inline constexpr double kFootholdDiscRadius = 0.045;  // m

// Feet: the model's LF, RF, LH, RH foot geoms (their world positions in `data`, and
// the sphere radius for the height of a foothold's disc below the foot centre).
struct FootGeoms {
  std::array<int, 4> id{};
  double radius = 0.0;
};

// Throws std::runtime_error when a foot geom is missing.
FootGeoms FindFootGeoms(const mjModel* model);

// Appends the markers of `state` to `scene` while it has room (returns how many were added).
int AddOverlay(const OverlayState& state, const FootGeoms& feet, const mjData* data, mjvScene* scene);

}  // namespace stride::sim
