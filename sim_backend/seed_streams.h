#pragma once

#include <cstdint>

namespace ipp::sim {

// The random sources of a simulated mission besides the planner, which
// takes the mission's seed itself.
enum class RandomSource : uint64_t {
  kDepthNoise = 1,
  kPoseNoise = 2,
  kSurfaceSamples = 3,
  kVolumeSamples = 4,
};

// The seed of one source of a mission, mixed from the mission's seed with
// SplitMix64's finaliser: each source of each seed draws a stream of its
// own, where seeds offset from the mission's (seed + 1, 2 seed + 1) had one
// mission's ground truth draw what its planner drew, and seed 1's depth
// noise what seed 3's planner drew.
constexpr uint64_t seed_of(uint64_t mission_seed, RandomSource source) {
  uint64_t z = mission_seed + static_cast<uint64_t>(source) * 0x9e3779b97f4a7c15ULL;
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

}  // namespace ipp::sim
