#include "tsdf_layer.h"

#include <cmath>

namespace ipp::map {

TsdfLayer::TsdfLayer(const MapConfig& config)
    : config_(config),
      grid_(config.voxel_size_m),
      truncation_(static_cast<float>(config.truncation_distance_m())),
      classifier_{static_cast<float>(config.unknown_weight_epsilon),
                  static_cast<float>(config.voxel_size_m), config.surface_evidence_frames} {}

const TsdfBlock* TsdfLayer::block(const BlockIndex& index) const {
  const auto it = blocks_.find(index);
  return it == blocks_.end() ? nullptr : it->second.get();
}

TsdfBlock* TsdfLayer::block(const BlockIndex& index) {
  const auto it = blocks_.find(index);
  return it == blocks_.end() ? nullptr : it->second.get();
}

void TsdfLayer::insert(const BlockIndex& index, std::unique_ptr<TsdfBlock> block) {
  blocks_[index] = std::move(block);
}

std::vector<BlockIndex> TsdfLayer::block_indices() const {
  std::vector<BlockIndex> out;
  out.reserve(blocks_.size());
  for (const auto& [index, block] : blocks_) out.push_back(index);
  return out;
}

VoxelSample TsdfLayer::voxel(const VoxelIndex& index) const {
  const TsdfBlock* b = block(VoxelGrid::block_of(index));
  if (b == nullptr) return {};
  return sample_in(*b, VoxelGrid::linear_in_block(index));
}

VoxelState TsdfLayer::obstacle_state(const VoxelIndex& index) const {
  const TsdfBlock* b = block(VoxelGrid::block_of(index));
  return b == nullptr ? VoxelState::kUnknown
                      : obstacle_state_in(*b, VoxelGrid::linear_in_block(index));
}

std::optional<float> TsdfLayer::interpolated_distance(const Eigen::Vector3d& point) const {
  // Offset by half a voxel so that `base` is the voxel whose centre is the
  // lower corner of the interpolation cell.
  const Eigen::Vector3d scaled = point / grid_.voxel_size() - Eigen::Vector3d::Constant(0.5);
  const Eigen::Vector3d floor = scaled.array().floor();
  const VoxelIndex base = floor.cast<int>();
  const Eigen::Vector3d t = scaled - floor;
  double result = 0.0;
  for (int corner = 0; corner < 8; ++corner) {
    const VoxelIndex offset{corner & 1, (corner >> 1) & 1, (corner >> 2) & 1};
    const VoxelSample sample = voxel(base + offset);
    if (sample.state == VoxelState::kUnknown) return std::nullopt;
    const double wx = offset.x() ? t.x() : 1.0 - t.x();
    const double wy = offset.y() ? t.y() : 1.0 - t.y();
    const double wz = offset.z() ? t.z() : 1.0 - t.z();
    result += wx * wy * wz * sample.distance_m;
  }
  return static_cast<float>(result);
}

std::size_t TsdfLayer::bytes() const {
  // Block payload plus the hash table: one node (key, pointer, hash link,
  // cached hash) per block and one bucket pointer per bucket.
  const std::size_t node_bytes = sizeof(BlockIndex) + sizeof(void*) * 2 + sizeof(std::size_t);
  return blocks_.size() * (sizeof(TsdfBlock) + node_bytes) + blocks_.bucket_count() * sizeof(void*);
}

}  // namespace ipp::map
