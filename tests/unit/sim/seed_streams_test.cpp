#include "sim_backend/seed_streams.h"

#include <gtest/gtest.h>

#include <set>

namespace ipp::sim {
namespace {

constexpr RandomSource kSources[] = {RandomSource::kDepthNoise, RandomSource::kPoseNoise,
                                     RandomSource::kSurfaceSamples, RandomSource::kVolumeSamples};

TEST(SeedStreams, NoSourceOfAnySeedSharesAStreamWithAnotherOrWithAPlanner) {
  constexpr uint64_t kSeeds = 2000;
  std::set<uint64_t> seeds;
  // The planners' own, the missions' seeds themselves.
  for (uint64_t seed = 0; seed < kSeeds; ++seed) seeds.insert(seed);
  for (uint64_t seed = 0; seed < kSeeds; ++seed) {
    for (const RandomSource source : kSources) seeds.insert(seed_of(seed, source));
  }
  EXPECT_EQ(seeds.size(), kSeeds * (1 + std::size(kSources)));
}

// Pinned, so that a change to the mixing, which changes every mission's run,
// is made knowingly: SplitMix64's first output from state 0 and one more.
TEST(SeedStreams, AreSplitMix64sOutputs) {
  static_assert(seed_of(0, RandomSource::kDepthNoise) == 0xe220a8397b1dcdafULL);
  EXPECT_EQ(seed_of(1, RandomSource::kDepthNoise), 0x910a2dec89025cc1ULL);
}

}  // namespace
}  // namespace ipp::sim
