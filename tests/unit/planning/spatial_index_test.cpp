#include "planning/spatial_index.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <map>
#include <random>

namespace ipp::planning {
namespace {

TEST(SpatialIndex, AgreesWithBruteForceWhileNodesComeAndGo) {
  SpatialIndex index;
  std::map<NodeId, Eigen::Vector3d> reference;
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> coordinate(-10, 10);
  NodeId next = 1;
  for (int round = 0; round < 3000; ++round) {
    if (reference.empty() || rng() % 3 != 0) {
      const Eigen::Vector3d p(coordinate(rng), coordinate(rng), coordinate(rng) / 4);
      index.insert(next, p);
      reference[next++] = p;
    } else {
      auto it = reference.begin();
      std::advance(it, rng() % reference.size());
      index.remove(it->first);
      reference.erase(it);
    }
    if (round % 100 != 0) continue;
    ASSERT_EQ(index.size(), reference.size());
    const Eigen::Vector3d query(coordinate(rng), coordinate(rng), 0.0);
    NodeId nearest = 0;
    double best = 1e18;
    std::vector<std::pair<double, NodeId>> close;
    for (const auto& [id, p] : reference) {
      const double d = (p - query).squaredNorm();
      if (d < best) {
        best = d;
        nearest = id;
      }
      if (d <= 9.0) close.emplace_back(d, id);
    }
    EXPECT_EQ(index.nearest(query), nearest);
    std::sort(close.begin(), close.end());
    const auto found = index.within(query, 3.0, 1000);
    ASSERT_EQ(found.size(), close.size());
    for (std::size_t i = 0; i < found.size(); ++i) EXPECT_EQ(found[i], close[i].second);
    EXPECT_EQ(index.within(query, 3.0, 5).size(), std::min<std::size_t>(5, close.size()));
    EXPECT_EQ(index.count_within(query, 3.0), close.size());
  }
}

// However the query is answered: by radius in a small index, by the nearest
// few in a large one.
TEST(SpatialIndex, ANodeAtTheRadiusOrARoundingErrorBeyondIsWithinIt) {
  SpatialIndex index;
  const double radius = 1.5;
  // 15 steps of 0.1 m add up to a hair more than 1.5 m.
  double summed = 0.0;
  for (int k = 0; k < 15; ++k) summed += 0.1;
  ASSERT_GT(summed, radius);
  index.insert(1, {0, 0, 0});
  index.insert(2, {radius, 0, 0});
  index.insert(3, {0, summed, 0});
  const auto expect_within = [&](std::size_t max_count) {
    const auto from_2 = index.within({radius, 0, 0}, radius, max_count);
    EXPECT_NE(std::find(from_2.begin(), from_2.end(), 1), from_2.end()) << max_count;
    const auto from_3 = index.within({0, summed, 0}, radius, max_count);
    EXPECT_NE(std::find(from_3.begin(), from_3.end(), 1), from_3.end()) << max_count;
  };
  expect_within(20);
  EXPECT_EQ(index.count_within({0, 0, 0}, radius), 3u);
  for (NodeId far = 10; far < 40; ++far) index.insert(far, {100.0 + far, 0, 0});
  expect_within(20);
}

TEST(SpatialIndex, KeptNeighbourhoodsMatchBruteForceWhileNodesComeMoveAndGo) {
  const Neighbourhood kept{1.5, 6};
  SpatialIndex index(kept);
  std::map<NodeId, Eigen::Vector3d> reference;
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> coordinate(-3, 3);
  const auto random_point = [&] {
    return Eigen::Vector3d(coordinate(rng), coordinate(rng), coordinate(rng) / 3);
  };
  NodeId next = 1;
  for (int round = 0; round < 1500; ++round) {
    const unsigned action = rng() % 4;
    if (reference.empty() || action < 2) {
      reference[next] = random_point();
      index.insert(next, reference[next]);
      ++next;
    } else {
      auto it = reference.begin();
      std::advance(it, rng() % reference.size());
      if (action == 2) {
        it->second = random_point();  // a move
        index.insert(it->first, it->second);
      } else {
        index.remove(it->first);
        reference.erase(it);
      }
    }
    if (round % 50 != 0) continue;
    for (const auto& [id, centre] : reference) {
      std::vector<std::pair<double, NodeId>> close;
      for (const auto& [other, p] : reference) {
        const double d = (p - centre).squaredNorm();
        if (d <= kept.radius * kept.radius) close.emplace_back(d, other);
      }
      std::sort(close.begin(), close.end());
      close.resize(std::min(close.size(), kept.count));
      const auto& held = index.neighbourhood(id);
      ASSERT_EQ(held.size(), close.size()) << "node " << id << " round " << round;
      for (std::size_t k = 0; k < held.size(); ++k) EXPECT_EQ(held[k], close[k].second);
      EXPECT_EQ(held.front(), id) << "a node is its own nearest";
    }
  }
}

TEST(SpatialIndex, MovingANodeReplacesItsPosition) {
  SpatialIndex index;
  index.insert(1, {0, 0, 0});
  index.insert(2, {5, 0, 0});
  index.insert(1, {10, 0, 0});
  EXPECT_EQ(index.size(), 2u);
  EXPECT_EQ(index.nearest({9, 0, 0}), 1u);
  EXPECT_EQ(index.nearest({1, 0, 0}), 2u);
  index.clear();
  EXPECT_FALSE(index.nearest({0, 0, 0}).has_value());
}

}  // namespace
}  // namespace ipp::planning
