// Depth image views shared by the depth models, the HAL and the elevation mapper.
//
// Conventions (the contract every producer of a depth image must follow):
// - The camera frame is the optical frame of the left imager: x right, y down, z forward
//   (OpenCV convention). MuJoCo cameras look along -z with y up: the optical frame is the
//   MuJoCo camera frame rotated by 180 deg about x.
// - A depth value is the planar depth z [m] along the optical axis (not the ray length).
//   0, negative, NaN or inf mean "no measurement".
// - Pixel (u, v) has its centre at integer coordinates; p_camera = z * ((u - cx) / fx,
//   (v - cy) / fy, 1). Row 0 is the top row of the image.
// Views do not own memory; they are cheap to copy.
#pragma once

#include <cmath>
#include <cstddef>

namespace stride::hal {

// Pinhole intrinsics in pixels for an image of width x height pixels.
struct PinholeIntrinsics {
  int width = 0;    // [px]
  int height = 0;   // [px]
  double fx = 0.0;  // [px]
  double fy = 0.0;  // [px]
  double cx = 0.0;  // [px]
  double cy = 0.0;  // [px]

  // Square pixels, principal point at the image centre, vertical field of view fovy
  // (how MuJoCo 2.2.2 defines a camera).
  static PinholeIntrinsics FromFovy(int width, int height, double fovy_deg) {
    PinholeIntrinsics k;
    k.width = width;
    k.height = height;
    k.fy = 0.5 * height / std::tan(0.5 * fovy_deg * M_PI / 180.0);
    k.fx = k.fy;
    k.cx = 0.5 * (width - 1);
    k.cy = 0.5 * (height - 1);
    return k;
  }
  bool Valid() const { return width > 0 && height > 0 && fx > 0.0 && fy > 0.0; }
};

// Read-only depth image [m], row-major with `row_stride` floats between rows.
struct DepthImageView {
  const float* data = nullptr;
  int width = 0;
  int height = 0;
  std::ptrdiff_t row_stride = 0;  // [floats]; width for a packed image

  float At(int u, int v) const { return data[v * row_stride + u]; }
};

// Writable depth image [m], same layout as DepthImageView.
struct MutableDepthView {
  float* data = nullptr;
  int width = 0;
  int height = 0;
  std::ptrdiff_t row_stride = 0;  // [floats]

  float& At(int u, int v) const { return data[v * row_stride + u]; }
  DepthImageView View() const { return {data, width, height, row_stride}; }
};

// True when a depth value is a measurement.
inline bool IsValidDepth(float z) { return std::isfinite(z) && z > 0.0f; }

}  // namespace stride::hal
