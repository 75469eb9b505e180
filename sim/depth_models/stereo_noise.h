// Stereo depth noise model: turns an ideal (rendered) depth image into what an active
// stereo camera such as the RealSense D435 reports.
//
// Model, per pixel of the left imager (the depth image's frame), in this order:
//  1. range limits on the true depth: z outside [min_range_m, max_range_m] -> no data;
//  2. grazing incidence: the angle between the viewing ray and the surface normal
//     (estimated from the depth image) above max_incidence_deg -> no data; between
//     grazing_ramp_start_deg and max_incidence_deg the dropout probability rises linearly;
//  3. stereo shadow: the second imager sits at +baseline_m along the optical x axis; a
//     point it cannot see (hidden behind a nearer surface, or outside its image) -> no
//     data;
//  4. random dropouts with probability random_dropout_probability;
//  5. disparity noise: d = fx * B / z, d' = d + N(0, sigma_disparity_px^2), quantised to
//     disparity_step_px, z' = fx * B / d'. To first order this is the depth noise
//     sigma_z = z^2 * sigma_d / (f * B);
//  6. range limits again on the noisy depth.
// "No data" is written as 0, like the D435 driver.
//
// sigma_disparity_px is in pixels of the given image: f (and with it the depth noise)
// scales with the resolution, so 424x240 is about twice as noisy as 848x480.
//
// Pure function: the output depends only on the input image, the config, the
// intrinsics and the frame seed. Real-time safe: no allocation, no exceptions.
#pragma once

#include <cstdint>

#include "hal/depth_image.h"

namespace stride::depth {

struct StereoNoiseConfig {
  double baseline_m = 0.050;                // [m] left->right imager, along optical +x
  double sigma_disparity_px = 0.08;         // [px] subpixel disparity noise (1 sigma)
  double disparity_step_px = 1.0 / 32.0;    // [px] disparity quantisation; 0 disables it
  double min_range_m = 0.17;                // [m] planar depth
  double max_range_m = 10.0;                // [m] planar depth
  bool stereo_shadow = true;                // drop points the second imager cannot see
  double max_incidence_deg = 80.0;          // [deg] ray-normal angle where dropout is certain
  double grazing_ramp_start_deg = 70.0;     // [deg] dropout probability starts rising here
  double random_dropout_probability = 0.0;  // [-] independent per pixel
  std::uint64_t seed = 1;                   // combined with the frame seed
};

// Throws std::invalid_argument with an actionable message when a field is out of range.
void ValidateStereoNoiseConfig(const StereoNoiseConfig& config);

// Counts of what the model did to one frame.
struct StereoNoiseStats {
  int input_valid = 0;      // pixels with a valid ideal depth
  int dropped_range = 0;    // outside the range limits (before or after noise)
  int dropped_grazing = 0;  // grazing incidence
  int dropped_shadow = 0;   // stereo shadow / outside the second imager
  int dropped_random = 0;   // random dropouts
  int output_valid = 0;     // pixels with a depth in the output
};

// Applies the model to `ideal` and writes `out` (same size; must not alias `ideal`).
// `frame_seed` (e.g. the frame index) selects the noise realisation together with
// config.seed. Sizes must match the intrinsics (checked; a mismatch returns false and
// leaves `out` untouched).
bool ApplyStereoNoise(const StereoNoiseConfig& config, const hal::PinholeIntrinsics& intrinsics,
                      const hal::DepthImageView& ideal, const hal::MutableDepthView& out, std::uint64_t frame_seed,
                      StereoNoiseStats* stats = nullptr);

// First-order depth noise of the model [m]: sigma_z = z^2 * sigma_d / (f * B).
inline double StereoDepthSigma(double z_m, double f_px, double baseline_m, double sigma_disparity_px) {
  return z_m * z_m * sigma_disparity_px / (f_px * baseline_m);
}

}  // namespace stride::depth
