#include "viewpoint_evaluator.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "motion_model.h"

namespace ipp::planning {
namespace {

// Gains this close count as equal.
constexpr double kTieTolerance = 1e-9;
// A field of view within this many sections (or radians) of a whole number
// of sections spans them exactly.
constexpr double kWholeSectionTolerance = 1e-6;

}  // namespace

ViewpointEvaluator::ViewpointEvaluator(const map::TsdfLayer& tsdf, const Gain& gain,
                                       const ViewConfig& view, double horizontal_fov_rad,
                                       CastMode mode)
    : tsdf_(tsdf),
      gain_(gain),
      caster_(tsdf, view),
      mode_(mode),
      sections_(view.yaw_sections),
      window_(std::clamp(
          static_cast<int>(std::ceil(horizontal_fov_rad / (2.0 * std::numbers::pi / sections_) -
                                     kWholeSectionTolerance)),
          1, sections_)),
      tan_half_vertical_fov_(std::tan(view.vertical_fov_rad / 2.0)),
      whole_sections_(window_ * 2.0 * std::numbers::pi / sections_ <=
                      horizontal_fov_rad + kWholeSectionTolerance),
      tan_half_horizontal_fov_(std::tan(horizontal_fov_rad / 2.0)) {
  for (int first = 0; first < sections_; ++first) {
    const double yaw = window_yaw(first);
    forward_.emplace_back(std::cos(yaw), std::sin(yaw));
  }
}

double ViewpointEvaluator::window_yaw(int first) const {
  return yaw_difference(0.0, (first + window_ / 2.0) * 2.0 * std::numbers::pi / sections_);
}

std::vector<ViewpointGain> ViewpointEvaluator::gains_by_yaw(const Eigen::Vector3d& position) {
  std::vector<ViewpointGain> windows(sections_);
  for (int first = 0; first < sections_; ++first) windows[first].yaw = window_yaw(first);
  for (const auto& voxel : caster_.cast(position, mode_, buffers_)) {
    const Eigen::Vector3d offset = tsdf_.grid().centre_of(voxel.index) - position;
    const double gain = gain_.voxel_gain(tsdf_, voxel.index, voxel.sample, offset.squaredNorm());
    if (gain == 0.0) continue;
    const double reach = std::abs(offset.z()) / tan_half_vertical_fov_;
    // The windows holding the voxel's section, each with the voxel inside
    // its image or not.
    for (int k = 0; k < window_; ++k) {
      const int first = (voxel.section - k + sections_) % sections_;
      const Eigen::Vector2d& forward = forward_[first];
      const double depth = offset.head<2>().dot(forward);
      if (depth < reach) continue;
      if (!whole_sections_ && std::abs(forward.x() * offset.y() - forward.y() * offset.x()) >
                                  depth * tan_half_horizontal_fov_) {
        continue;
      }
      windows[first].gain += gain;
    }
  }
  return windows;
}

ViewpointGain ViewpointEvaluator::evaluate(const Eigen::Vector3d& position, double preferred_yaw) {
  ViewpointGain best{-1.0, 0.0};
  double best_turn = 0.0;
  for (const ViewpointGain& window : gains_by_yaw(position)) {
    const double turn = std::abs(yaw_difference(preferred_yaw, window.yaw));
    const double tie = kTieTolerance * std::max(1.0, std::abs(best.gain));
    if (window.gain > best.gain + tie || (window.gain >= best.gain - tie && turn < best_turn)) {
      best = window;
      best_turn = turn;
    }
  }
  return best;
}

}  // namespace ipp::planning
