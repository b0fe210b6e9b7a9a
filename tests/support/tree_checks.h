#pragma once

#include <gtest/gtest.h>

#include <random>
#include <set>
#include <vector>

#include "planning/planning_tree.h"

namespace ipp::testing {

// A tree of `size` nodes besides the root, each under a random earlier one,
// with random positions, gains and costs.
inline void fill_random(planning::PlanningTree& tree, unsigned seed, int size) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::vector<planning::NodeId> ids{tree.reset({})};
  for (int i = 0; i < size; ++i) {
    const planning::NodeId parent = ids[rng() % ids.size()];
    ids.push_back(tree.add(parent, {Eigen::Vector3d(unit(rng), unit(rng), unit(rng)), 0.0},
                           10 * unit(rng), 0.1 + unit(rng)));
  }
}

// v_GN by its definition: the best sum(g) / sum(c) of any node in the subtree.
inline double brute_force_gn(const planning::PlanningTree& tree, planning::NodeId id) {
  double best = 0.0;
  for (const planning::NodeId other : tree.breadth_first()) {
    if (!tree.is_ancestor(id, other)) continue;
    double g = 0.0;
    double c = 0.0;
    for (planning::NodeId n = other; n != tree.root(); n = tree.node(n).parent) {
      g += tree.node(n).gain;
      c += tree.node(n).cost;
    }
    best = std::max(best, c > 0 ? g / c : 0.0);
  }
  return best;
}

// A tree: every live node reached once from the root, links both ways.
inline void expect_valid_tree(const planning::PlanningTree& tree) {
  const auto order = tree.breadth_first();
  const std::set<planning::NodeId> unique(order.begin(), order.end());
  EXPECT_EQ(unique.size(), order.size()) << "a node reached twice: a cycle";
  EXPECT_EQ(order.size(), tree.size()) << "every node reachable from the root";
  for (const planning::NodeId id : order) {
    if (id == tree.root()) continue;
    const auto& siblings = tree.node(tree.node(id).parent).children;
    EXPECT_EQ(std::count(siblings.begin(), siblings.end(), id), 1);
  }
}

}  // namespace ipp::testing
