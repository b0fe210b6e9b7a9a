#pragma once

#include <array>
#include <cmath>
#include <cstdint>

#include "voxel_grid.h"

namespace ipp::map {

// 16^3 TSDF voxels, stored as arrays (7 bytes a voxel): the distance
// quantised to int16 over [-truncation, +truncation], the weight as float,
// and the surface evidence (frames that measured a point inside the voxel,
// less frames that saw it free, within [0, cap]). The quantisation step is
// truncation / 32767 (9 um at 0.3 m), far below any sensor noise.
class TsdfBlock {
 public:
  explicit TsdfBlock(float truncation_m)
      : to_metres_(truncation_m / kQuantMax), to_quant_(kQuantMax / truncation_m) {
    distance_.fill(kQuantMax);
    weight_.fill(0.0f);
    evidence_.fill(0);
  }

  float distance(int i) const { return distance_[i] * to_metres_; }
  float weight(int i) const { return weight_[i]; }
  uint8_t evidence(int i) const { return evidence_[i]; }

  void set(int i, float distance_m, float weight) {
    distance_[i] = quantise(distance_m);
    weight_[i] = weight;
  }
  void set_evidence(int i, uint8_t evidence) { evidence_[i] = evidence; }

  static constexpr std::size_t bytes_per_voxel() {
    return sizeof(int16_t) + sizeof(float) + sizeof(uint8_t);
  }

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
  std::array<uint8_t, kBlockVoxels> evidence_;
};

}  // namespace ipp::map
