#pragma once

#include <Eigen/Core>

#include <array>
#include <vector>

namespace ipp::planning {

// A direction of a coarse-to-fine sequence and how far it was from the
// directions before it when it was added.
struct SequencedDirection {
  Eigen::Vector3d direction;  // unit
  // The angle to the nearest earlier direction (pi for the first): every
  // direction of the band lies within this angle of one of the earlier ones.
  double spacing_rad;
  // Directions of one stage have spacings within a factor kStageRatio; the
  // stages run coarse to fine, each swept row by row.
  int stage;
  // The nearest directions of earlier stages, nearest first (-1 past the
  // last).
  std::array<int, 6> neighbours;
};

// Directions over the band of elevations [-half_elevation, half_elevation]
// (all azimuths), chosen in farthest-point order: each is the one of the band
// farthest from all before it. Every prefix is then spread evenly, and the
// spacing falls smoothly along it rather than halving in steps as a refined
// lattice's does. Stops before the first direction closer than
// `min_spacing_rad` to the earlier ones. Chosen among a Fibonacci lattice a
// few times finer, so the sequence is deterministic. Returned stage by stage,
// each stage in rows of elevation as wide as its spacing, by azimuth within a
// row: neighbouring rays are cast one after the other.
std::vector<SequencedDirection> farthest_point_directions(double half_elevation_rad,
                                                          double min_spacing_rad);

inline constexpr double kStageRatio = 1.189207115;  // 2^(1/4)

}  // namespace ipp::planning
