#pragma once

#include "gain.h"

namespace ipp::planning {

// Surface frontiers (Yoder & Scherer): observed surface voxels that border
// unknown space count one.
class SurfaceFrontierGain final : public Gain {
 public:
  double voxel_gain(const map::TsdfLayer& tsdf, const map::VoxelIndex& voxel,
                    const map::VoxelSample& sample, double) const override {
    return sample.state == map::VoxelState::kOccupied &&
                   has_neighbour_in_state(tsdf, voxel, map::VoxelState::kUnknown)
               ? 1.0
               : 0.0;
  }
};

}  // namespace ipp::planning
