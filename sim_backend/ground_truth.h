#pragma once

#include <Eigen/Core>

#include <vector>

#include "mujoco_world.h"

namespace ipp::sim {

struct Region {
  Eigen::Vector3d min;
  Eigen::Vector3d max;
  bool contains(const Eigen::Vector3d& p) const {
    return (p.array() >= min.array()).all() && (p.array() <= max.array()).all();
  }
};

// What the evaluation compares the server's map against: points spread over
// the surfaces of the world's geoms inside the target region (none buried
// inside another geom), and points of the region's free space, where a
// perfect map would be observed.
struct GroundTruth {
  std::vector<Eigen::Vector3d> surface_points;
  std::vector<Eigen::Vector3d> free_points;
};

// About one surface point per `surface_m`^2 of area and one free point per
// `volume_m`^3 of volume.
struct GroundTruthSpacing {
  double surface_m = 0.1;
  double volume_m = 0.25;
  // The most surface points drawn. Points are drawn over each geom's whole
  // surface and those outside the target dropped, so a fine spacing over a
  // large world costs time and memory without bound; beyond this the
  // sampling fails instead.
  double max_surface_draws = 5e7;
};

// Drawn from the mission's seed (its own streams, seed_streams.h). Planes,
// boxes, spheres, capsules, cylinders, ellipsoids, meshes and height fields;
// the MAV's own geom is ignored. Throws std::runtime_error when the surfaces need more
// than `max_surface_draws` points.
GroundTruth sample_ground_truth(const MujocoWorld& world, const Region& target,
                                const GroundTruthSpacing& spacing, uint64_t seed);

// Whether `point` lies strictly inside a world geom (planes: below them).
bool inside_any_geom(const MujocoWorld& world, const Eigen::Vector3d& point, double margin_m = 0.0);

}  // namespace ipp::sim
