#include "service/sequence_tracker.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <random>
#include <set>

namespace ipp::service {
namespace {

constexpr std::size_t kUnbounded = 1'000'000;

TEST(SequenceTracker, RecognisesDuplicatesAndMergesRuns) {
  SequenceTracker tracker(kUnbounded);
  EXPECT_TRUE(tracker.insert(5));
  EXPECT_FALSE(tracker.insert(5));
  EXPECT_TRUE(tracker.insert(7));
  EXPECT_EQ(tracker.interval_count(), 2u);
  EXPECT_TRUE(tracker.insert(6));  // bridges 5 and 7
  EXPECT_EQ(tracker.interval_count(), 1u);
  EXPECT_TRUE(tracker.contains(6));
  EXPECT_FALSE(tracker.contains(4));
  EXPECT_FALSE(tracker.contains(8));
  EXPECT_TRUE(tracker.insert(0));
  EXPECT_TRUE(tracker.insert(UINT64_MAX));
  EXPECT_TRUE(tracker.contains(UINT64_MAX));
  EXPECT_FALSE(tracker.insert(UINT64_MAX));
}

TEST(SequenceTracker, MatchesASetUnderRandomOrder) {
  std::vector<uint64_t> numbers(2000);
  for (std::size_t i = 0; i < numbers.size(); ++i) numbers[i] = i / 2 * 3;  // pairs, gaps
  std::shuffle(numbers.begin(), numbers.end(), std::mt19937(4));
  SequenceTracker tracker(kUnbounded);
  std::set<uint64_t> reference;
  for (const uint64_t n : numbers) {
    EXPECT_EQ(tracker.insert(n), reference.insert(n).second);
  }
  for (uint64_t n = 0; n < 3100; ++n) EXPECT_EQ(tracker.contains(n), reference.contains(n)) << n;
  EXPECT_EQ(tracker.interval_count(), reference.size());

  SequenceTracker in_order(kUnbounded);
  for (uint64_t n = 0; n < 100000; ++n) in_order.insert(n);
  EXPECT_EQ(in_order.interval_count(), 1u) << "memory stays flat for an unbroken stream";
}

TEST(SequenceTracker, BeyondItsIntervalsForgetsTheLowestGap) {
  SequenceTracker tracker(3);
  for (const uint64_t n : {1, 3, 5}) tracker.insert(n);
  EXPECT_EQ(tracker.interval_count(), 3u);
  tracker.insert(7);
  EXPECT_EQ(tracker.interval_count(), 3u);
  EXPECT_EQ(tracker.gaps_forgotten(), 1u);
  EXPECT_TRUE(tracker.contains(2)) << "the lowest gap is taken as seen";
  EXPECT_FALSE(tracker.insert(2));
  EXPECT_FALSE(tracker.contains(4));
  EXPECT_FALSE(tracker.contains(6));
  EXPECT_TRUE(tracker.insert(6)) << "later gaps are kept";
  // Every second number of a long stream: memory stays bounded.
  for (uint64_t n = 10; n < 100'000; n += 2) tracker.insert(n);
  EXPECT_EQ(tracker.interval_count(), 3u);
  EXPECT_FALSE(tracker.contains(99'997));
  EXPECT_TRUE(tracker.contains(99'998));
}

}  // namespace
}  // namespace ipp::service
