#pragma once

#include <array>
#include <cmath>
#include <cstdint>

#include "voxel_grid.h"
#include "voxel_state.h"

namespace ipp::map {

// 16^3 TSDF voxels, stored as arrays (7.25 bytes a voxel): the distance
// quantised to int16 over [-truncation, +truncation], the weight as float,
// the surface evidence (frames that measured a point inside the voxel, less
// frames that saw it free, within [0, cap]), and the voxel's state by the
// layer's classifier in two bits, kept with every update: ray casting reads
// the state alone, which keeps the voxels a gain evaluation passes through in
// the caches. The quantisation step is truncation / 32767 (9 um at 0.3 m), far
// below any sensor noise.
class TsdfBlock {
 public:
  TsdfBlock(float truncation_m, const VoxelClassifier& classifier)
      : to_metres_(truncation_m / kQuantMax),
        to_quant_(kQuantMax / truncation_m),
        classifier_(classifier) {
    distance_.fill(kQuantMax);
    weight_.fill(0.0f);
    evidence_.fill(0);
    static_assert(static_cast<int>(VoxelState::kUnknown) == 0);
    state_.fill(0);
  }

  float distance(int i) const { return distance_[i] * to_metres_; }
  float weight(int i) const { return weight_[i]; }
  uint8_t evidence(int i) const { return evidence_[i]; }
  VoxelState state(int i) const {
    return static_cast<VoxelState>((state_[byte_of(i)] >> state_shift(i)) & kStateMask);
  }

  void set(int i, float distance_m, float weight) { store(i, quantise(distance_m), weight); }
  // Stores `average_m`, the weighted average of the stored distance and
  // `measured_m`. Where rounding would keep the stored distance although the
  // measurement lies a step or more from it, the distance moves one step
  // towards the measurement: at a weight near the cap a frame moves the
  // average less than half a step even for a surface a few centimetres
  // away, and the voxel would never follow a surface that moved.
  void merge(int i, float average_m, float measured_m, float weight) {
    int16_t stored = quantise(average_m);
    const int16_t measured = quantise(measured_m);
    if (stored == distance_[i] && measured != stored) stored += measured > stored ? 1 : -1;
    store(i, stored, weight);
  }
  void set_evidence(int i, uint8_t evidence) { evidence_[i] = evidence; }

  static constexpr double bytes_per_voxel() {
    return sizeof(int16_t) + sizeof(float) + sizeof(uint8_t) + 1.0 / kStatesPerByte;
  }

 private:
  static constexpr float kQuantMax = 32767.0f;
  static constexpr int kStatesPerByte = 4;
  static constexpr int kStateMask = 3;

  void store(int i, int16_t quantised, float weight) {
    distance_[i] = quantised;
    weight_[i] = weight;
    uint8_t& states = state_[byte_of(i)];
    states = static_cast<uint8_t>(
        (states & ~(kStateMask << state_shift(i))) |
        (static_cast<int>(classifier_(distance(i), weight)) << state_shift(i)));
  }

  // Unsigned, as indices are: signed division and remainder cost a ray
  // casting step several instructions more.
  static unsigned byte_of(int i) { return static_cast<unsigned>(i) / kStatesPerByte; }
  static unsigned state_shift(int i) { return 2 * (static_cast<unsigned>(i) % kStatesPerByte); }

  int16_t quantise(float distance_m) const {
    const float q = std::nearbyint(distance_m * to_quant_);
    return static_cast<int16_t>(q > kQuantMax ? kQuantMax : (q < -kQuantMax ? -kQuantMax : q));
  }

  float to_metres_;
  float to_quant_;
  VoxelClassifier classifier_;
  std::array<int16_t, kBlockVoxels> distance_;
  std::array<float, kBlockVoxels> weight_;
  std::array<uint8_t, kBlockVoxels> evidence_;
  std::array<uint8_t, kBlockVoxels / kStatesPerByte> state_;
};

}  // namespace ipp::map
