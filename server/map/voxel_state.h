#pragma once

#include <cstdint>

namespace ipp::map {

enum class VoxelState : uint8_t { kUnknown, kFree, kOccupied };

// DESIGN.md §4: unknown at or below the weight epsilon; occupied within one
// voxel of the surface or behind it; free otherwise. As an obstacle (for the
// distance field and occupancy maps) a voxel is occupied also while it holds
// surface evidence: measured points in more frames than it was seen free.
struct VoxelClassifier {
  float unknown_weight_epsilon = 1e-4f;
  float voxel_size_m = 0.1f;
  // Evidence at which a voxel is an obstacle whatever its distance; 0 leaves
  // the distance alone to decide.
  int held_evidence = 0;

  VoxelState operator()(float distance_m, float weight) const {
    if (weight <= unknown_weight_epsilon) return VoxelState::kUnknown;
    return distance_m < voxel_size_m ? VoxelState::kOccupied : VoxelState::kFree;
  }

  // From the voxel's state by this classifier.
  VoxelState obstacle(VoxelState state, uint8_t evidence) const {
    const bool held = held_evidence > 0 && evidence >= held_evidence;
    return state == VoxelState::kFree && held ? VoxelState::kOccupied : state;
  }
};

}  // namespace ipp::map
