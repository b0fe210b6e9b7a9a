#pragma once

#include <algorithm>

#include "gain.h"

namespace ipp::planning {

// The paper's reconstruction gain g_rec (eq. 4): unknown voxels next to an
// observed surface count one; observed surface voxels count their impact
// factor eta = 1 / (1 + z^2 w / N_rays), rescaled above eta_min, where
// N_rays = (s f / z)^2 is how many of the camera's rays cross the voxel at
// distance z (voxel size s, focal length f in pixels).
class ReconstructionGain final : public Gain {
 public:
  ReconstructionGain(double min_impact_factor, double focal_length_px)
      : eta_min_(min_impact_factor), focal_length_px_(focal_length_px) {}

  double impact_factor(double weight, double distance_m, double voxel_size_m) const {
    const double rays_per_side = voxel_size_m * focal_length_px_ / distance_m;
    const double rays = std::max(1.0, rays_per_side * rays_per_side);
    return 1.0 / (1.0 + distance_m * distance_m * weight / rays);
  }

  double voxel_gain(const map::TsdfLayer& tsdf, const map::VoxelIndex& voxel,
                    const map::VoxelSample& sample, double distance_m) const override {
    if (sample.state == map::VoxelState::kUnknown) {
      return has_neighbour_in_state(tsdf, voxel, map::VoxelState::kOccupied) ? 1.0 : 0.0;
    }
    if (sample.state != map::VoxelState::kOccupied) return 0.0;
    const double eta =
        impact_factor(sample.weight, std::max(distance_m, 1e-3), tsdf.grid().voxel_size());
    return eta > eta_min_ ? (eta - eta_min_) / (1.0 - eta_min_) : 0.0;
  }

 private:
  double eta_min_;
  double focal_length_px_;
};

}  // namespace ipp::planning
