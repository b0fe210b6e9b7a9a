#include "nearest_depth_pyramid.h"

#include <algorithm>
#include <limits>

namespace ipp::map {

NearestDepthPyramid::NearestDepthPyramid(const DepthFrame& frame) {
  const auto& camera = frame.camera;
  constexpr float kNone = std::numeric_limits<float>::infinity();
  Level base{camera.width, camera.height, std::vector<float>(frame.depth_m.size(), kNone)};
  for (std::size_t i = 0; i < frame.depth_m.size(); ++i) {
    const float depth = frame.depth_m[i];
    if (depth >= camera.min_range_m && depth <= camera.max_range_m) base.depth[i] = depth;
  }
  levels_.push_back(std::move(base));
  while (levels_.back().width > 1 || levels_.back().height > 1) {
    const Level& fine = levels_.back();
    Level coarse{(fine.width + 1) / 2, (fine.height + 1) / 2, {}};
    coarse.depth.assign(static_cast<std::size_t>(coarse.width) * coarse.height, kNone);
    for (int y = 0; y < fine.height; ++y) {
      for (int x = 0; x < fine.width; ++x) {
        float& cell = coarse.depth[static_cast<std::size_t>(y / 2) * coarse.width + x / 2];
        cell = std::min(cell, fine.depth[static_cast<std::size_t>(y) * fine.width + x]);
      }
    }
    levels_.push_back(std::move(coarse));
  }
}

}  // namespace ipp::map
