#include "gain.h"

#include <array>

#include "reconstruction_gain.h"
#include "surface_frontier_gain.h"
#include "unknown_volume_gain.h"
#include "voxel_confidence_gain.h"

namespace ipp::planning {

bool has_neighbour_in_state(const map::TsdfLayer& tsdf, const map::VoxelIndex& voxel,
                            map::VoxelState state) {
  static const std::array<map::VoxelIndex, 6> kSteps = {
      map::VoxelIndex(1, 0, 0),  map::VoxelIndex(-1, 0, 0), map::VoxelIndex(0, 1, 0),
      map::VoxelIndex(0, -1, 0), map::VoxelIndex(0, 0, 1),  map::VoxelIndex(0, 0, -1)};
  for (const auto& step : kSteps) {
    if (tsdf.state(voxel + step) == state) return true;
  }
  return false;
}

std::unique_ptr<Gain> make_gain(const PlannerConfig& config) {
  switch (config.gain) {
    case GainKind::kUnknownVolume:
      return std::make_unique<UnknownVolumeGain>();
    case GainKind::kSurfaceFrontier:
      return std::make_unique<SurfaceFrontierGain>();
    case GainKind::kVoxelConfidence:
      return std::make_unique<VoxelConfidenceGain>(config.confidence_weight_threshold);
    case GainKind::kReconstruction:
      return std::make_unique<ReconstructionGain>(config.min_impact_factor);
  }
  return std::make_unique<UnknownVolumeGain>();
}

}  // namespace ipp::planning
