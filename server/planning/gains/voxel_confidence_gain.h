#pragma once

#include "gain.h"

namespace ipp::planning {

// Voxel confidence (after Song & Jo, as the paper compares it in §VII-B):
// unknown voxels and surface voxels whose weight is still below the threshold
// count one each. The paper thresholds a "normalized" weight without saying
// by what; this is the map's own weight, the sum of 1/z^2 over the frames
// (one frame from 1.6 m reaches 0.4, from 5 m ten frames do).
class VoxelConfidenceGain final : public Gain {
 public:
  explicit VoxelConfidenceGain(double weight_threshold) : threshold_(weight_threshold) {}

  double voxel_gain(const map::TsdfLayer&, const map::VoxelIndex&, const map::VoxelSample& sample,
                    double) const override {
    if (sample.state == map::VoxelState::kUnknown) return 1.0;
    if (sample.state != map::VoxelState::kOccupied) return 0.0;
    return sample.weight < threshold_ ? 1.0 : 0.0;
  }

 private:
  double threshold_;
};

}  // namespace ipp::planning
