#pragma once

#include <Eigen/Core>

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <functional>

namespace ipp::map {

// Global voxel coordinates and block coordinates are integer grids; voxel
// (i, j, k) covers [i, i+1) * voxel_size along each axis, its centre at
// (i + 0.5) * voxel_size.
using VoxelIndex = Eigen::Vector3i;
using BlockIndex = Eigen::Vector3i;

inline constexpr int kBlockSide = 16;
inline constexpr int kBlockVoxels = kBlockSide * kBlockSide * kBlockSide;
inline constexpr int kBlockShift = 4;  // log2(kBlockSide)

struct IndexHash {
  std::size_t operator()(const Eigen::Vector3i& index) const {
    // Large primes spread neighbouring indices over the table (Teschner et al.).
    return static_cast<std::size_t>(index.x()) * 73856093u ^
           static_cast<std::size_t>(index.y()) * 19349669u ^
           static_cast<std::size_t>(index.z()) * 83492791u;
  }
};

// Converts between metric points, global voxel indices and block-local ones.
class VoxelGrid {
 public:
  explicit VoxelGrid(double voxel_size_m)
      : voxel_size_(voxel_size_m), inverse_voxel_size_(1.0 / voxel_size_m) {}

  double voxel_size() const { return voxel_size_; }
  double block_size() const { return voxel_size_ * kBlockSide; }

  // Floors by truncating and stepping down below zero: std::floor is a long
  // instruction sequence without SSE4.1, and ray casting asks this per ray.
  VoxelIndex voxel_of(const Eigen::Vector3d& point) const {
    const Eigen::Vector3d scaled = point * inverse_voxel_size_;
    VoxelIndex voxel;
    for (int axis = 0; axis < 3; ++axis) {
      const int truncated = static_cast<int>(scaled[axis]);
      voxel[axis] = truncated - static_cast<int>(scaled[axis] < truncated);
    }
    return voxel;
  }
  Eigen::Vector3d centre_of(const VoxelIndex& voxel) const {
    return (voxel.cast<double>().array() + 0.5).matrix() * voxel_size_;
  }
  // Arithmetic shift floors negative indices too.
  static BlockIndex block_of(const VoxelIndex& voxel) {
    return {voxel.x() >> kBlockShift, voxel.y() >> kBlockShift, voxel.z() >> kBlockShift};
  }
  static int linear_in_block(const VoxelIndex& voxel) {
    const int mask = kBlockSide - 1;
    return (voxel.x() & mask) + kBlockSide * ((voxel.y() & mask) + kBlockSide * (voxel.z() & mask));
  }
  static VoxelIndex first_voxel_of(const BlockIndex& block) { return block * kBlockSide; }
  static VoxelIndex local_of(int linear) {
    return {linear % kBlockSide, (linear / kBlockSide) % kBlockSide,
            linear / (kBlockSide * kBlockSide)};
  }

 private:
  double voxel_size_;
  double inverse_voxel_size_;
};

}  // namespace ipp::map
