#pragma once

#include <memory>
#include <optional>
#include <unordered_map>
#include <vector>

#include "map_config.h"
#include "tsdf_block.h"
#include "voxel_grid.h"
#include "voxel_state.h"

namespace ipp::map {

struct VoxelSample {
  VoxelState state = VoxelState::kUnknown;
  float distance_m = 0.0f;
  float weight = 0.0f;
};

// Hashed blocks of TSDF voxels; memory grows with observed space only.
class TsdfLayer {
 public:
  explicit TsdfLayer(const MapConfig& config);

  const MapConfig& config() const { return config_; }
  const VoxelGrid& grid() const { return grid_; }
  float truncation_m() const { return truncation_; }
  const VoxelClassifier& classifier() const { return classifier_; }

  const TsdfBlock* block(const BlockIndex& index) const;
  TsdfBlock* block(const BlockIndex& index);
  // Adopts a block built elsewhere (the integrator fills blocks off-layer).
  void insert(const BlockIndex& index, std::unique_ptr<TsdfBlock> block);
  std::vector<BlockIndex> block_indices() const;
  std::size_t block_count() const { return blocks_.size(); }

  // The voxel's sample; unallocated voxels are unknown.
  VoxelSample voxel(const VoxelIndex& index) const;
  VoxelState state(const VoxelIndex& index) const { return voxel(index).state; }
  // The sample of voxel `linear` of a block of this layer.
  VoxelSample sample_in(const TsdfBlock& block, int linear) const {
    return {block.state(linear), block.distance(linear), block.weight(linear)};
  }
  // The state as an obstacle (VoxelClassifier::obstacle).
  VoxelState obstacle_state_in(const TsdfBlock& block, int linear) const {
    return classifier_.obstacle(block.state(linear), block.evidence(linear));
  }
  VoxelState obstacle_state(const VoxelIndex& index) const;
  // State of the voxel containing `point`.
  VoxelSample at(const Eigen::Vector3d& point) const { return voxel(grid_.voxel_of(point)); }
  // Trilinear distance between the eight voxel centres around `point`;
  // nothing unless all eight are observed.
  std::optional<float> interpolated_distance(const Eigen::Vector3d& point) const;

  std::size_t bytes() const;

 private:
  MapConfig config_;
  VoxelGrid grid_;
  float truncation_;
  VoxelClassifier classifier_;
  std::unordered_map<BlockIndex, std::unique_ptr<TsdfBlock>, IndexHash> blocks_;
};

}  // namespace ipp::map
