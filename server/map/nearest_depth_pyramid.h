#pragma once

#include <algorithm>
#include <bit>
#include <limits>
#include <vector>

#include "depth_frame.h"

namespace ipp::map {

// Nearest measured depth over square image regions, from a pyramid of
// minima over 2^l x 2^l pixel tiles. Pixels without a return within range
// count as infinitely far.
class NearestDepthPyramid {
 public:
  explicit NearestDepthPyramid(const DepthFrame& frame);

  // The nearest depth among pixels within radius_px of (u, v) along each
  // image axis, or a little beyond (whole tiles are compared).
  // Inline: the integrator asks once per carved voxel.
  float nearest(float u, float v, float radius_px) const {
    // Tiles at least as wide as the region: it spans at most three per axis.
    const int level =
        std::min(static_cast<int>(std::bit_width(static_cast<unsigned>(2.0f * radius_px))),
                 static_cast<int>(levels_.size()) - 1);
    const Level& tiles = levels_[level];
    const Level& pixels = levels_.front();
    const int x0 = std::clamp(static_cast<int>(u - radius_px), 0, pixels.width - 1) >> level;
    const int x1 = std::clamp(static_cast<int>(u + radius_px), 0, pixels.width - 1) >> level;
    const int y0 = std::clamp(static_cast<int>(v - radius_px), 0, pixels.height - 1) >> level;
    const int y1 = std::clamp(static_cast<int>(v + radius_px), 0, pixels.height - 1) >> level;
    float nearest = std::numeric_limits<float>::infinity();
    for (int y = y0; y <= y1; ++y) {
      for (int x = x0; x <= x1; ++x) {
        nearest = std::min(nearest, tiles.depth[static_cast<std::size_t>(y) * tiles.width + x]);
      }
    }
    return nearest;
  }

 private:
  struct Level {
    int width = 0;
    int height = 0;
    std::vector<float> depth;
  };
  std::vector<Level> levels_;
};

}  // namespace ipp::map
