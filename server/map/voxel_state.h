#pragma once

#include <cstdint>

namespace ipp::map {

enum class VoxelState : uint8_t { kUnknown, kFree, kOccupied };

// DESIGN.md §4: unknown at or below the weight epsilon; occupied within one voxel
// of the surface or behind it; free otherwise.
inline VoxelState classify(float distance_m, float weight, float unknown_weight_epsilon,
                           float voxel_size_m) {
  if (weight <= unknown_weight_epsilon) return VoxelState::kUnknown;
  return distance_m < voxel_size_m ? VoxelState::kOccupied : VoxelState::kFree;
}

}  // namespace ipp::map
