#pragma once

#include "gain.h"

namespace ipp::planning {

// Exploration: every unknown voxel in view counts one.
class UnknownVolumeGain final : public Gain {
 public:
  double voxel_gain(const map::TsdfLayer&, const map::VoxelIndex&, const map::VoxelSample& sample,
                    double) const override {
    return sample.state == map::VoxelState::kUnknown ? 1.0 : 0.0;
  }
};

}  // namespace ipp::planning
