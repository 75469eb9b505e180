// Writes complete MuJoCo scenes (terrain + the robot model by <include>) from
// SceneParams. Same parameters and seed -> the same files, byte for byte.
//
// Conventions: flat ground is the plane z = 0; terrain geoms are static with
// contype 0 / conaffinity 1 (they collide with the robot, not with each other) and
// carry the seeded noise texture that stereo matching needs; the video sees a look of
// its own instead (terrain_look.h: tints, checker ground, edge strips; no collision,
// a geom group the depth camera does not render). `statistic extent` and
// `visual map znear/zfar` are fixed so rendered depth linearises the same way in
// every scene: z_near = 0.05 * 2 = 0.1 m, z_far = 10 * 2 = 20 m.
#pragma once

#include <string>

#include "terrain_scenes/scene_params.h"

namespace stride::scenes {

inline constexpr double kStatisticExtent = 2.0;  // m
inline constexpr double kMapZnear = 0.05;        // fraction of extent
inline constexpr double kMapZfar = 10.0;         // fraction of extent
inline constexpr const char* kTextureFile = "terrain_texture.png";

// kOff leaves out the video look (terrain_look.h): the physics and the depth camera's
// images are the same either way, only the video differs.
enum class VideoLook { kOn, kOff };

// The scene MJCF text; `robot_include` is the path of models/anymal/anymal.xml
// relative to the folder the scene is written to (MuJoCo resolves includes that way).
std::string GenerateSceneXml(const SceneParams& params, const std::string& robot_include,
                             VideoLook video_look = VideoLook::kOn);

// Writes `<dir>/scene.xml` and `<dir>/terrain_texture.png` (dir is created).
// Returns the path of scene.xml. Throws std::runtime_error on I/O failure.
std::string WriteScene(const SceneParams& params, const std::string& dir, const std::string& robot_model_path,
                       VideoLook video_look = VideoLook::kOn);

}  // namespace stride::scenes
