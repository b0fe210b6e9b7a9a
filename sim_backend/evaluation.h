#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <optional>
#include <vector>

namespace ipp::sim {

// What the server's map says at one ground-truth point (QueryMap's answer).
struct MapSample {
  bool observed = false;      // free or occupied, not unknown
  bool interpolated = false;  // a TSDF distance exists there
  double distance_m = 0.0;
};

// The figures the paper reports, from the map at ground-truth points.
struct MapQuality {
  // Share of the target's free space the map has observed.
  double explored_ratio = 0.0;
  // Share of the target's surface points where the map has a TSDF distance.
  double surface_coverage = 0.0;
  // |TSDF| at covered surface points, capped at the truncation distance
  // (voxblox's evaluation); none while no surface point is covered, which
  // is no error at all rather than an error of zero.
  std::optional<double> mean_error_m;
  std::optional<double> rmse_m;
  std::size_t surface_points = 0;
  std::size_t volume_points = 0;
};

// The reconstruction error at a covered surface point: |TSDF| capped at the
// truncation distance (voxblox's evaluation).
inline double capped_error(const MapSample& sample, double truncation_m) {
  return std::min(std::abs(sample.distance_m), truncation_m);
}

MapQuality evaluate_map(const std::vector<MapSample>& at_surface_points,
                        const std::vector<MapSample>& at_volume_points, double truncation_m);

}  // namespace ipp::sim
