#include "nearest_depth_table.h"

namespace ipp::map {

NearestDepthTable::NearestDepthTable(const DepthFrame& frame, int max_level)
    : width_(frame.camera.width), height_(frame.camera.height) {
  constexpr float kNone = std::numeric_limits<float>::infinity();
  const auto& camera = frame.camera;
  std::vector<float> base(frame.depth_m.size(), kNone);
  for (std::size_t i = 0; i < base.size(); ++i) {
    const float depth = frame.depth_m[i];
    if (depth >= camera.min_range_m && depth <= camera.max_range_m) base[i] = depth;
  }
  levels_.push_back(std::move(base));
  for (int level = 1; level <= max_level && (1 << level) <= std::min(width_, height_); ++level) {
    const std::vector<float>& finer = levels_.back();
    const int half = 1 << (level - 1);
    std::vector<float> coarser(finer.size(), kNone);
    // A window is the four half-size windows at its corners; those reaching
    // past the image are never asked for.
#pragma omp parallel for schedule(static)
    for (int y = 0; y <= height_ - 2 * half; ++y) {
      for (int x = 0; x <= width_ - 2 * half; ++x) {
        const std::size_t i = static_cast<std::size_t>(y) * width_ + x;
        const std::size_t below = i + static_cast<std::size_t>(half) * width_;
        coarser[i] = std::min(std::min(finer[i], finer[i + half]),
                              std::min(finer[below], finer[below + half]));
      }
    }
    levels_.push_back(std::move(coarser));
  }
}

}  // namespace ipp::map
