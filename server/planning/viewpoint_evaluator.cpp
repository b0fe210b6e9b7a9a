#include "viewpoint_evaluator.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "motion_model.h"

namespace ipp::planning {
namespace {

// Gains this close count as equal.
constexpr double kTieTolerance = 1e-9;

}  // namespace

ViewpointEvaluator::ViewpointEvaluator(const map::TsdfLayer& tsdf, const Gain& gain,
                                       const ViewConfig& view, double horizontal_fov_rad,
                                       CastMode mode)
    : tsdf_(tsdf),
      gain_(gain),
      caster_(tsdf, view),
      mode_(mode),
      sections_(view.yaw_sections),
      window_(std::clamp(static_cast<int>(std::lround(
                             horizontal_fov_rad / (2.0 * std::numbers::pi / view.yaw_sections))),
                         1, view.yaw_sections)) {}

ViewpointGain ViewpointEvaluator::evaluate(const Eigen::Vector3d& position, double preferred_yaw) {
  std::vector<double> section_gain(sections_, 0.0);
  for (const auto& voxel : caster_.cast(position, mode_, buffers_)) {
    section_gain[voxel.section] +=
        gain_.voxel_gain(tsdf_, voxel.index, voxel.sample, voxel.distance_m);
  }
  const double width = 2.0 * std::numbers::pi / sections_;
  ViewpointGain best{-1.0, 0.0};
  double best_turn = 0.0;
  for (int first = 0; first < sections_; ++first) {
    double total = 0.0;
    for (int k = 0; k < window_; ++k) total += section_gain[(first + k) % sections_];
    const double yaw = yaw_difference(0.0, (first + window_ / 2.0) * width);
    const double turn = std::abs(yaw_difference(preferred_yaw, yaw));
    const double tie = kTieTolerance * std::max(1.0, std::abs(best.gain));
    if (total > best.gain + tie || (total >= best.gain - tie && turn < best_turn)) {
      best = {total, yaw};
      best_turn = turn;
    }
  }
  return best;
}

}  // namespace ipp::planning
