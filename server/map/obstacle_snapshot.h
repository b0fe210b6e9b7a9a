#pragma once

#include <cstdint>
#include <vector>

#include "tsdf_layer.h"

namespace ipp::map {

// The obstacle state (TsdfLayer::obstacle_state) of every voxel of a TSDF's
// blocks, copied out at once, two bits a voxel: an export builds its OctoMap
// from the copy while the map goes on integrating frames, rather than holding
// the map for the whole conversion (tens of times the copy's time).
class ObstacleSnapshot {
 public:
  explicit ObstacleSnapshot(const TsdfLayer& tsdf);

  const VoxelGrid& grid() const { return grid_; }
  std::size_t block_count() const { return blocks_.size(); }
  BlockIndex block_index(std::size_t block) const { return blocks_[block]; }
  VoxelState state(std::size_t block, int linear) const {
    const std::size_t bit = bit_of(block, linear);
    return static_cast<VoxelState>((bits_[bit / 64] >> (bit % 64)) & 3u);
  }

 private:
  static std::size_t bit_of(std::size_t block, int linear) {
    return 2 * (block * kBlockVoxels + static_cast<std::size_t>(linear));
  }

  VoxelGrid grid_;
  std::vector<BlockIndex> blocks_;
  std::vector<uint64_t> bits_;
};

}  // namespace ipp::map
