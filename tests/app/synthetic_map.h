// Synthetic map snapshots for the map service and terrain query tests: every layer
// written from a known terrain (height function, normal function, holes, unsafe cells),
// so the true geometry is the oracle.
#pragma once

#include <cmath>
#include <cstdint>
#include <functional>

#include "app/map_service.h"

namespace stride::app::testing {

struct SyntheticTerrain {
  std::function<double(double x, double y)> height;  // [m] at a cell centre
  std::function<Eigen::Vector3d(double x, double y)> normal = [](double, double) { return Eigen::Vector3d::UnitZ(); };
  std::function<bool(double x, double y)> hole = [](double, double) { return false; };
  std::function<bool(double x, double y)> unsafe = [](double, double) { return false; };
  std::function<bool(double x, double y)> filled = [](double, double) { return false; };  // known, not observed
  double variance_m2 = 1e-4;
};

// A snapshot of size_x x size_y cells of `resolution` whose element (0, 0) is the cell
// with global index (min_index_x, min_index_y).
inline void FillSnapshot(const SyntheticTerrain& t, int min_index_x, int min_index_y, int size_x, int size_y,
                         double resolution, MapSnapshot* s) {
  perception::SubmapLayers& L = s->layers;
  L.min_index_x = min_index_x;
  L.min_index_y = min_index_y;
  L.size_x = size_x;
  L.size_y = size_y;
  L.resolution = resolution;
  for (cv::Mat* m : {&L.observed, &L.known, &L.binary}) m->create(size_x, size_y, CV_8U);
  for (cv::Mat* m : {&L.elevation, &L.variance, &L.normal_x, &L.normal_y, &L.normal_z, &L.score}) {
    m->create(size_x, size_y, CV_32F);
  }
  const float nan = std::nanf("");
  for (int i = 0; i < size_x; ++i)
    for (int j = 0; j < size_y; ++j) {
      const double x = (min_index_x + i + 0.5) * resolution, y = (min_index_y + j + 0.5) * resolution;
      const bool known = !t.hole(x, y);
      const Eigen::Vector3d n = t.normal(x, y);
      const bool safe = known && !t.unsafe(x, y);
      L.known.at<std::uint8_t>(i, j) = known;
      L.observed.at<std::uint8_t>(i, j) = known && !t.filled(x, y);
      L.elevation.at<float>(i, j) = known ? static_cast<float>(t.height(x, y)) : nan;
      L.variance.at<float>(i, j) = known ? static_cast<float>(t.variance_m2) : nan;
      L.normal_x.at<float>(i, j) = known ? static_cast<float>(n.x()) : nan;
      L.normal_y.at<float>(i, j) = known ? static_cast<float>(n.y()) : nan;
      L.normal_z.at<float>(i, j) = known ? static_cast<float>(n.z()) : nan;
      L.score.at<float>(i, j) = safe ? 1.0f : 0.0f;
      L.binary.at<std::uint8_t>(i, j) = safe;
    }
  s->sequence = 1;
}

}  // namespace stride::app::testing
