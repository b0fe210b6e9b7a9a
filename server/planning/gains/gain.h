#pragma once

#include <memory>

#include "map/tsdf_layer.h"
#include "planning/planner_config.h"

namespace ipp::planning {

// Information a viewpoint gains from one voxel it sees at the square root of
// `squared_distance_m2` (the square is what the gains use, and a square root
// per visible voxel is a measurable share of a gain evaluation); a
// viewpoint's gain is the sum over its visible voxels (each counted once).
// Of the sample, ray casting reads the state of every voxel, the distance and
// weight of occupied voxels only (VisibleVoxel). A free voxel gains nothing:
// ray casting does not report free voxels.
class Gain {
 public:
  virtual ~Gain() = default;
  virtual double voxel_gain(const map::TsdfLayer& tsdf, const map::VoxelIndex& voxel,
                            const map::VoxelSample& sample, double squared_distance_m2) const = 0;
};

// Whether any of the six face neighbours of `voxel` is in `state`.
bool has_neighbour_in_state(const map::TsdfLayer& tsdf, const map::VoxelIndex& voxel,
                            map::VoxelState state);

std::unique_ptr<Gain> make_gain(const PlannerConfig& config);

}  // namespace ipp::planning
