#pragma once

#include <gtest/gtest.h>

#include <random>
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

// A tree: every live node reached once from the root, links both ways. The
// walk marks what it reached, so that a cycle fails rather than loops.
inline void expect_valid_tree(const planning::PlanningTree& tree) {
  ASSERT_FALSE(tree.empty());
  EXPECT_EQ(tree.node(tree.root()).parent, planning::kNoNode);
  std::vector<bool> reached(tree.slot_count(), false);
  std::vector<planning::NodeId> frontier{tree.root()};
  reached[planning::PlanningTree::slot(tree.root())] = true;
  std::size_t count = 0;
  while (!frontier.empty()) {
    const planning::NodeId id = frontier.back();
    frontier.pop_back();
    ++count;
    for (const planning::NodeId child : tree.node(id).children) {
      ASSERT_TRUE(tree.contains(child)) << "a child removed: " << child;
      ASSERT_FALSE(reached[planning::PlanningTree::slot(child)])
          << "a node reached twice: a cycle, or two parents (" << child << ")";
      reached[planning::PlanningTree::slot(child)] = true;
      EXPECT_EQ(tree.node(child).parent, id) << "the child's parent link";
      frontier.push_back(child);
    }
  }
  EXPECT_EQ(count, tree.size()) << "every node reachable from the root";
}

}  // namespace ipp::testing
