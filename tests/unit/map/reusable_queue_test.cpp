#include "map/reusable_queue.h"

#include <gtest/gtest.h>

#include <deque>
#include <random>

namespace ipp::map {
namespace {

TEST(ReusableQueue, KeepsFirstInFirstOutAcrossWrapsAndGrowth) {
  // Random runs of pushes and pops against std::deque: the ring wraps many
  // times and grows while wrapped.
  ReusableQueue<int> queue;
  std::deque<int> expected;
  std::mt19937 rng(5);
  int next = 0;
  for (int round = 0; round < 2000; ++round) {
    const int pushes = std::uniform_int_distribution<int>(0, 600)(rng);
    for (int i = 0; i < pushes; ++i) {
      queue.push(next);
      expected.push_back(next++);
    }
    const int pops = std::uniform_int_distribution<int>(0, 600)(rng);
    for (int i = 0; i < pops && !expected.empty(); ++i) {
      ASSERT_FALSE(queue.empty());
      ASSERT_EQ(queue.pop(), expected.front());
      expected.pop_front();
    }
    ASSERT_EQ(queue.empty(), expected.empty());
  }
  while (!expected.empty()) {
    ASSERT_EQ(queue.pop(), expected.front());
    expected.pop_front();
  }
  EXPECT_TRUE(queue.empty());
}

}  // namespace
}  // namespace ipp::map
