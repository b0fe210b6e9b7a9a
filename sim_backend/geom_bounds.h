#pragma once

#include <mujoco/mujoco.h>
#include <Eigen/Geometry>

#include <optional>

namespace ipp::sim {

// The axis-aligned box in the world that holds geom `g` at its pose in `d`:
// the box round its shape in its own frame (a mesh's vertices, a height
// field from its base to its highest elevation, and so on), turned into the
// world. None for a plane, which is unbounded.
std::optional<Eigen::AlignedBox3d> world_bounds(const mjModel* m, const mjData* d, int g);

}  // namespace ipp::sim
