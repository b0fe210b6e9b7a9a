#pragma once

#include <array>
#include <cmath>
#include <cstdint>

#include "voxel_grid.h"

namespace ipp::map {

// 16^3 TSDF voxels, stored as arrays (6 bytes a voxel): the distance
// quantised to int16 over [-truncation, +truncation], the weight as float.
// The quantisation step is truncation / 32767 (9 um at 0.3 m), far below any
// sensor noise.
class TsdfBlock {
 public:
  explicit TsdfBlock(float truncation_m)
      : to_metres_(truncation_m / kQuantMax), to_quant_(kQuantMax / truncation_m) {
    distance_.fill(kQuantMax);
    weight_.fill(0.0f);
  }

  float distance(int i) const { return distance_[i] * to_metres_; }
  float weight(int i) const { return weight_[i]; }

  void set(int i, float distance_m, float weight) {
    distance_[i] = quantise(distance_m);
    weight_[i] = weight;
  }

  static constexpr std::size_t bytes_per_voxel() { return sizeof(int16_t) + sizeof(float); }

 private:
  static constexpr float kQuantMax = 32767.0f;

  int16_t quantise(float distance_m) const {
    const float q = std::nearbyint(distance_m * to_quant_);
    return static_cast<int16_t>(q > kQuantMax ? kQuantMax : (q < -kQuantMax ? -kQuantMax : q));
  }

  float to_metres_;
  float to_quant_;
  std::array<int16_t, kBlockVoxels> distance_;
  std::array<float, kBlockVoxels> weight_;
};

}  // namespace ipp::map
