#include "terrain_scenes/terrain_texture.h"

#include <opencv2/imgproc.hpp>
#include <random>

namespace stride::scenes {

cv::Mat MakeTerrainTexture(std::uint32_t seed, int size) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> uniform(0.0f, 1.0f);
  cv::Mat sum = cv::Mat::zeros(size, size, CV_32F);
  // octaves of tileable value noise: coarse cells upsampled with wrap-around
  float amplitude = 1.0f, total = 0.0f;
  for (int cells = 8; cells <= size / 2; cells *= 2) {
    cv::Mat coarse(cells, cells, CV_32F);
    for (int r = 0; r < cells; ++r)
      for (int c = 0; c < cells; ++c) coarse.at<float>(r, c) = uniform(rng);
    cv::Mat padded;
    cv::copyMakeBorder(coarse, padded, 1, 1, 1, 1, cv::BORDER_WRAP);
    cv::Mat fine;
    const int scale = size / cells;
    cv::resize(padded, fine, cv::Size((cells + 2) * scale, (cells + 2) * scale), 0, 0, cv::INTER_CUBIC);
    sum += amplitude * fine(cv::Rect(scale, scale, size, size));
    total += amplitude;
    amplitude *= 0.75f;
  }
  sum /= total;
  cv::Mat grey;
  cv::normalize(sum, grey, 40, 220, cv::NORM_MINMAX, CV_8U);
  cv::Mat color;
  cv::merge(std::vector<cv::Mat>{grey * 0.85, grey * 0.95, grey}, color);  // BGR, warm grey
  return color;
}

}  // namespace stride::scenes
