#pragma once

#include <algorithm>
#include <bit>
#include <limits>
#include <vector>

#include "depth_frame.h"

namespace ipp::map {

// Nearest measured depth over square image windows, exactly, from a sparse
// table: level l holds the minimum over the 2^l x 2^l pixels from each pixel
// on, so that a few overlapping windows cover any square. Pixels without a
// return within range count as infinitely far.
class NearestDepthTable {
 public:
  // Windows up to 2^max_level pixels wide; wider squares take more of them.
  explicit NearestDepthTable(const DepthFrame& frame, int max_level = 6);

  // The nearest depth among the pixels within radius_px of (u, v) along each
  // image axis, clipped to the image. Inline: the integrator asks once per
  // carved voxel.
  float nearest(float u, float v, float radius_px) const {
    const int x0 = std::clamp(static_cast<int>(u - radius_px), 0, width_ - 1);
    const int x1 = std::clamp(static_cast<int>(u + radius_px), 0, width_ - 1);
    const int y0 = std::clamp(static_cast<int>(v - radius_px), 0, height_ - 1);
    const int y1 = std::clamp(static_cast<int>(v + radius_px), 0, height_ - 1);
    const int shortest = std::min(x1 - x0, y1 - y0) + 1;
    const int level =
        std::min(static_cast<int>(std::bit_width(static_cast<unsigned>(shortest))) - 1,
                 static_cast<int>(levels_.size()) - 1);
    const int window = 1 << level;
    const std::vector<float>& minima = levels_[level];
    float nearest = std::numeric_limits<float>::infinity();
    // Windows from each side's start, the last one flush with its end.
    for (int y = y0;; y += window) {
      const int top = std::min(y, y1 - window + 1);
      for (int x = x0;; x += window) {
        const int left = std::min(x, x1 - window + 1);
        nearest = std::min(nearest, minima[static_cast<std::size_t>(top) * width_ + left]);
        if (left == x1 - window + 1) break;
      }
      if (top == y1 - window + 1) break;
    }
    return nearest;
  }

 private:
  int width_;
  int height_;
  std::vector<std::vector<float>> levels_;
};

}  // namespace ipp::map
