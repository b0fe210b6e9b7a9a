#include "obstacle_snapshot.h"

namespace ipp::map {

static_assert(static_cast<unsigned>(VoxelState::kOccupied) < 4, "a state fits two bits");
static_assert(2 * kBlockVoxels % 64 == 0, "blocks start on whole words");

ObstacleSnapshot::ObstacleSnapshot(const TsdfLayer& tsdf)
    : grid_(tsdf.grid()), blocks_(tsdf.block_indices()) {
  bits_.assign(blocks_.size() * (2 * kBlockVoxels / 64), 0);
  for (std::size_t b = 0; b < blocks_.size(); ++b) {
    const TsdfBlock& block = *tsdf.block(blocks_[b]);
    for (int linear = 0; linear < kBlockVoxels; ++linear) {
      const std::size_t bit = bit_of(b, linear);
      bits_[bit / 64] |= static_cast<uint64_t>(tsdf.obstacle_state_in(block, linear)) << (bit % 64);
    }
  }
}

}  // namespace ipp::map
