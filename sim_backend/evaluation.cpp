#include "evaluation.h"

#include <algorithm>
#include <cmath>

namespace ipp::sim {

MapQuality evaluate_map(const std::vector<MapSample>& at_surface_points,
                        const std::vector<MapSample>& at_volume_points, double truncation_m) {
  MapQuality quality;
  quality.surface_points = at_surface_points.size();
  quality.volume_points = at_volume_points.size();
  const auto observed = std::count_if(at_volume_points.begin(), at_volume_points.end(),
                                      [](const MapSample& s) { return s.observed; });
  if (!at_volume_points.empty()) {
    quality.explored_ratio = static_cast<double>(observed) / at_volume_points.size();
  }
  std::size_t covered = 0;
  double sum = 0.0;
  double sum_squares = 0.0;
  for (const auto& sample : at_surface_points) {
    if (!sample.interpolated) continue;
    const double error = capped_error(sample, truncation_m);
    ++covered;
    sum += error;
    sum_squares += error * error;
  }
  if (!at_surface_points.empty()) {
    quality.surface_coverage = static_cast<double>(covered) / at_surface_points.size();
  }
  if (covered > 0) {
    quality.mean_error_m = sum / covered;
    quality.rmse_m = std::sqrt(sum_squares / covered);
  }
  return quality;
}

}  // namespace ipp::sim
