#pragma once

#include <algorithm>

#include "gain.h"

namespace ipp::planning {

// Voxel confidence (after Song & Jo): unknown voxels count one, surface voxels
// whose weight is still below the threshold count the share of confidence they
// lack, 1 - w / threshold.
class VoxelConfidenceGain final : public Gain {
 public:
  explicit VoxelConfidenceGain(double weight_threshold) : threshold_(weight_threshold) {}

  double voxel_gain(const map::TsdfLayer&, const map::VoxelIndex&, const map::VoxelSample& sample,
                    double) const override {
    if (sample.state == map::VoxelState::kUnknown) return 1.0;
    if (sample.state != map::VoxelState::kOccupied) return 0.0;
    return std::max(0.0, 1.0 - sample.weight / threshold_);
  }

 private:
  double threshold_;
};

}  // namespace ipp::planning
