// A seeded, multi-scale grey-value noise texture for terrain surfaces: rich enough
// for stereo block matching at 0.3-3 m, deterministic for a given seed.
#pragma once

#include <cstdint>
#include <opencv2/core.hpp>

namespace stride::scenes {

// `size` x `size` 8-bit, 3-channel image. Same seed -> identical pixels.
cv::Mat MakeTerrainTexture(std::uint32_t seed, int size = 512);

}  // namespace stride::scenes
