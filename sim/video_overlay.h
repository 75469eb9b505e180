// Markers of what the controller thought (video_overlay_log.h), added to a MuJoCo scene
// after mjv_updateScene and before mjr_render (decoration geoms: drawn, never simulated):
//   planned footholds:    a magenta disc on the ground under each leg's next touch-down
//   support polygon:      cyan bars between the stance feet of the plan's current phase
//                         (a bar for two feet, a triangle or quadrilateral for more)
//   estimated contact:    a translucent ball around each foot, green for contact, red
//                         for none (no ball while the estimate is unknown)
// and a legend of these colours drawn into each frame (DrawOverlayLegend).
#pragma once

#include <mujoco/mujoco.h>

#include <array>
#include <cstdint>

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

// Where the legend went in the frame [pixels, from the top-left corner].
struct LegendBox {
  int x = 0, y = 0, width = 0, height = 0;
};

// Draws the legend of the markers into a frame (`rgb`: width x height x 3 bytes, top row
// first) at its top-left corner: on a darkened panel, one row per marker with a swatch
// of its colour and what it means ("planned foothold", "support polygon", "contact
// (estimate)", "no contact (estimate)"). Rows are 1/22 of the frame height (at least 14
// pixels), so the text stays legible from 320 x 240 up; nothing outside the panel changes.
LegendBox DrawOverlayLegend(std::uint8_t* rgb, int width, int height);

}  // namespace stride::sim
