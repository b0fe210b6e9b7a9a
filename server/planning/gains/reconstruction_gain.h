#pragma once

#include <algorithm>

#include "gain.h"

namespace ipp::planning {

// The paper's reconstruction gain g_rec (eq. 4): unknown voxels next to an
// observed surface count one; observed surface voxels count their impact
// factor eta = 1 / (1 + z^2 w / N_rays), rescaled above eta_min. N_rays, the
// rays that add weight to a voxel in one frame, is 1 here: the projective
// integrator updates each voxel once per frame with 1/z^2. (Counting the
// camera's (s f / z)^2 rays per voxel, as a ray-casting integrator would,
// kept surfaces seen a hundred times near eta = 1, and the city's vehicle
// kept looking at the same walls.)
class ReconstructionGain final : public Gain {
 public:
  explicit ReconstructionGain(double min_impact_factor) : eta_min_(min_impact_factor) {}

  static double impact_factor(double weight, double squared_distance_m2) {
    return 1.0 / (1.0 + squared_distance_m2 * weight);
  }

  double voxel_gain(const map::TsdfLayer& tsdf, const map::VoxelIndex& voxel,
                    const map::VoxelSample& sample, double squared_distance_m2) const override {
    if (sample.state == map::VoxelState::kUnknown) {
      return has_neighbour_in_state(tsdf, voxel, map::VoxelState::kOccupied) ? 1.0 : 0.0;
    }
    if (sample.state != map::VoxelState::kOccupied) return 0.0;
    const double eta = impact_factor(sample.weight, squared_distance_m2);
    return eta > eta_min_ ? (eta - eta_min_) / (1.0 - eta_min_) : 0.0;
  }

 private:
  double eta_min_;
};

}  // namespace ipp::planning
