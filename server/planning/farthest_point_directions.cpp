#include "farthest_point_directions.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <queue>
#include <tuple>
#include <utility>

namespace ipp::planning {
namespace {

// Points on the unit sphere binned into cubic cells, for queries within a
// chord of a point.
class SphereGrid {
 public:
  SphereGrid(const std::vector<Eigen::Vector3d>& points, double cell)
      : points_(points), cell_(cell), side_(static_cast<int>(std::ceil(2.0 / cell)) + 1) {
    std::vector<int> count(static_cast<std::size_t>(side_) * side_ * side_ + 1, 0);
    for (const auto& p : points_) ++count[cell_of(p) + 1];
    for (std::size_t c = 1; c < count.size(); ++c) count[c] += count[c - 1];
    first_ = count;
    members_.resize(points_.size());
    for (int i = 0; i < static_cast<int>(points_.size()); ++i) {
      members_[count[cell_of(points_[i])]++] = i;
    }
  }

  // Calls `visit(index, chord)` for every point within `chord` of `p`.
  template <typename Visit>
  void within(const Eigen::Vector3d& p, double chord, Visit&& visit) const {
    const Eigen::Vector3i low = coordinates(p - Eigen::Vector3d::Constant(chord));
    const Eigen::Vector3i high = coordinates(p + Eigen::Vector3d::Constant(chord));
    for (int z = low.z(); z <= high.z(); ++z) {
      for (int y = low.y(); y <= high.y(); ++y) {
        for (int x = low.x(); x <= high.x(); ++x) {
          const int c = (z * side_ + y) * side_ + x;
          for (int m = first_[c]; m < first_[c + 1]; ++m) {
            const int i = members_[m];
            const double d = (points_[i] - p).norm();
            if (d <= chord) visit(i, d);
          }
        }
      }
    }
  }

 private:
  Eigen::Vector3i coordinates(const Eigen::Vector3d& p) const {
    return ((p.array() + 1.0) / cell_).floor().cast<int>().max(0).min(side_ - 1);
  }
  int cell_of(const Eigen::Vector3d& p) const {
    const Eigen::Vector3i c = coordinates(p);
    return (c.z() * side_ + c.y()) * side_ + c.x();
  }

  const std::vector<Eigen::Vector3d>& points_;
  double cell_;
  int side_;
  std::vector<int> first_;
  std::vector<int> members_;
};

double angle_of_chord(double chord) {
  return 2.0 * std::asin(std::min(1.0, chord / 2.0));
}
double chord_of_angle(double angle) {
  return 2.0 * std::sin(std::min(angle, std::numbers::pi) / 2.0);
}

// A Fibonacci lattice of the sphere cut to the band, with the band's two edge
// circles added so that its border is covered as well as its inside.
std::vector<Eigen::Vector3d> band_candidates(double half_elevation, double spacing) {
  const double z_max = std::sin(half_elevation);
  const int total = static_cast<int>(std::ceil(4.0 * std::numbers::pi / (spacing * spacing)));
  const double golden_angle = std::numbers::pi * (3.0 - std::sqrt(5.0));
  std::vector<Eigen::Vector3d> candidates;
  for (int i = 0; i < total; ++i) {
    const double z = 1.0 - (2.0 * i + 1.0) / total;
    if (std::abs(z) > z_max) continue;
    const double r = std::sqrt(1.0 - z * z);
    candidates.emplace_back(r * std::cos(golden_angle * i), r * std::sin(golden_angle * i), z);
  }
  const double r = std::cos(half_elevation);
  const int around = static_cast<int>(std::ceil(2.0 * std::numbers::pi * r / spacing));
  for (const double z : {-z_max, z_max}) {
    for (int i = 0; i < around; ++i) {
      const double azimuth = 2.0 * std::numbers::pi * i / around;
      candidates.emplace_back(r * std::cos(azimuth), r * std::sin(azimuth), z);
    }
  }
  return candidates;
}

// The candidates in farthest-point order down to `min_spacing_rad`, with the
// angle from each to the ones before it.
struct FarthestPoints {
  std::vector<Eigen::Vector3d> directions;
  std::vector<double> spacing_rad;
};
FarthestPoints choose_farthest(const std::vector<Eigen::Vector3d>& candidates,
                               double min_spacing_rad) {
  const SphereGrid grid(candidates, 2.0 * min_spacing_rad);
  // Chord from each candidate to the nearest chosen direction; a max-heap of
  // (chord, candidate) whose entries are stale once the chord has shrunk.
  std::vector<double> nearest(candidates.size(), std::numeric_limits<double>::infinity());
  std::priority_queue<std::pair<double, int>> farthest;
  FarthestPoints chosen;
  // The first: the candidate nearest the horizon at azimuth 0.
  int next = 0;
  for (int i = 1; i < static_cast<int>(candidates.size()); ++i) {
    if (candidates[i].x() > candidates[next].x()) next = i;
  }
  double next_chord = 2.0;
  const double min_chord = chord_of_angle(min_spacing_rad);
  while (next_chord >= min_chord) {
    chosen.directions.push_back(candidates[next]);
    chosen.spacing_rad.push_back(chosen.directions.size() == 1 ? std::numbers::pi
                                                               : angle_of_chord(next_chord));
    nearest[next] = 0.0;
    grid.within(candidates[next], next_chord, [&](int i, double chord) {
      if (chord < nearest[i]) {
        nearest[i] = chord;
        farthest.emplace(chord, i);
      }
    });
    next_chord = 0.0;
    while (!farthest.empty()) {
      const auto [chord, i] = farthest.top();
      farthest.pop();
      if (chord == nearest[i] && chord > 0.0) {
        next = i;
        next_chord = chord;
        break;
      }
    }
  }
  return chosen;
}

int stage_of(double spacing_rad) {
  return static_cast<int>(
      std::floor(std::log2(std::numbers::pi / spacing_rad) / std::log2(kStageRatio)));
}

}  // namespace

std::vector<SequencedDirection> farthest_point_directions(double half_elevation_rad,
                                                          double min_spacing_rad) {
  // Candidates well below the last spacing, so that the sequence's spacing
  // is not limited by them.
  const FarthestPoints chosen =
      choose_farthest(band_candidates(half_elevation_rad, min_spacing_rad / 2.5), min_spacing_rad);
  const int count = static_cast<int>(chosen.directions.size());
  std::vector<int> stage(count);
  // Stage by stage, and by rows and azimuth within one.
  std::vector<std::tuple<int, int, double, int>> keys(count);
  for (int k = 0; k < count; ++k) {
    const Eigen::Vector3d& d = chosen.directions[k];
    stage[k] = stage_of(chosen.spacing_rad[k]);
    const double row_height = std::numbers::pi * std::pow(kStageRatio, -stage[k]);
    const int row =
        static_cast<int>(std::floor((std::asin(d.z()) + half_elevation_rad) / row_height));
    keys[k] = {stage[k], row, std::atan2(d.y(), d.x()), k};
  }
  std::sort(keys.begin(), keys.end());
  std::vector<int> position(count);
  for (int p = 0; p < count; ++p) position[std::get<3>(keys[p])] = p;

  const SphereGrid grid(chosen.directions, 2.0 * min_spacing_rad);
  std::vector<SequencedDirection> sequence(count);
  std::vector<std::pair<double, int>> around;
  for (int k = 0; k < count; ++k) {
    around.clear();
    grid.within(chosen.directions[k], chord_of_angle(3.0 * chosen.spacing_rad[k]),
                [&](int j, double chord) {
                  if (stage[j] < stage[k]) around.emplace_back(chord, position[j]);
                });
    std::sort(around.begin(), around.end());
    SequencedDirection& direction = sequence[position[k]];
    direction.direction = chosen.directions[k];
    direction.spacing_rad = chosen.spacing_rad[k];
    direction.stage = stage[k];
    direction.neighbours.fill(-1);
    for (std::size_t n = 0; n < std::min(around.size(), direction.neighbours.size()); ++n) {
      direction.neighbours[n] = around[n].second;
    }
  }
  return sequence;
}

}  // namespace ipp::planning
