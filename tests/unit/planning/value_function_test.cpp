#include "planning/value_function.h"
#include "support/tree_checks.h"

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <random>
#include <utility>
#include <vector>

namespace ipp::planning {
namespace {

TEST(ValueFunction, GlobalNormalisationMatchesItsDefinition) {
  PlannerConfig config;
  config.value = ValueKind::kGlobalNormalization;
  PlanningTree tree;
  testing::fill_random(tree, 3, 300);
  ValueFunction(config).update(tree);
  for (const NodeId id : tree.breadth_first()) {
    EXPECT_NEAR(tree.node(id).value, testing::brute_force_gn(tree, id), 1e-9) << id;
  }
}

TEST(ValueFunction, LinearAndExponentialAccumulateAlongThePath) {
  PlanningTree tree;
  const NodeId root = tree.reset({});
  const NodeId a = tree.add(root, {}, 10.0, 2.0);
  const NodeId b = tree.add(a, {}, 4.0, 1.0);
  PlannerConfig linear;
  linear.value = ValueKind::kLinear;  // alpha 3
  ValueFunction(linear).update(tree);
  EXPECT_DOUBLE_EQ(tree.node(a).score, 10.0 - 3.0 * 2.0);
  EXPECT_DOUBLE_EQ(tree.node(b).score, 4.0 + 4.0 - 3.0);
  EXPECT_DOUBLE_EQ(tree.node(a).value, 5.0);
  PlannerConfig exponential;
  exponential.value = ValueKind::kExponential;  // lambda 0.5
  ValueFunction(exponential).update(tree);
  EXPECT_DOUBLE_EQ(tree.node(b).score, 10.0 * std::exp(-1.0) + 4.0 * std::exp(-0.5));
  EXPECT_DOUBLE_EQ(tree.node(root).value, tree.node(b).score);
  // Discounted by the cost from the root: 2, then 2 + 1.
  exponential.exponential_accumulated_cost = true;
  ValueFunction(exponential).update(tree);
  EXPECT_DOUBLE_EQ(tree.node(b).score, 10.0 * std::exp(-1.0) + 4.0 * std::exp(-1.5));
}

// Rewiring's case: a new node joins, and nodes elsewhere in the tree (with
// their subtrees) move under it. Scoring only what moved must leave every
// node exactly as a pass over the whole tree does.
TEST(ValueFunction, ScoringWhatMovedMatchesAWholePassExactly) {
  for (const auto& [kind, accumulated] :
       {std::pair(ValueKind::kGlobalNormalization, false), std::pair(ValueKind::kLinear, false),
        std::pair(ValueKind::kExponential, false), std::pair(ValueKind::kExponential, true)}) {
    PlannerConfig config;
    config.value = kind;
    config.exponential_accumulated_cost = accumulated;
    const ValueFunction values(config);
    PlanningTree tree;
    testing::fill_random(tree, 5, 400);
    values.update(tree);
    std::mt19937 rng(11);
    int moves = 0;
    for (int round = 0; round < 60; ++round) {
      const auto nodes = tree.breadth_first();
      const NodeId under = nodes[rng() % nodes.size()];
      const NodeId hub = tree.add(under, {}, 20.0 * (rng() % 100) / 100.0, 0.2);
      // As an expansion leaves it: the new leaf scored, values raised above.
      const auto path = values.extend(tree.node(under), tree.node(hub).gain, 0.2);
      tree.node(hub).gain_sum = path.gain_sum;
      tree.node(hub).cost_sum = path.cost_sum;
      tree.node(hub).score = tree.node(hub).value = path.score;
      for (NodeId n = under; n != kNoNode; n = tree.node(n).parent) {
        tree.node(n).value = std::max(tree.node(n).value, path.score);
      }
      std::vector<NodeId> moved;
      std::vector<NodeId> old_parents;
      for (int k = 0; k < 4; ++k) {
        const NodeId node = nodes[rng() % nodes.size()];
        if (node == tree.root() || tree.node(node).parent == hub) continue;
        const NodeId old_parent = tree.node(node).parent;
        if (!tree.reparent(node, hub, 0.1 + (rng() % 10) / 10.0)) continue;
        moved.push_back(node);
        old_parents.push_back(old_parent);
      }
      values.update_moved(tree, moved, old_parents);
      moves += static_cast<int>(moved.size());
      std::vector<std::array<double, 4>> incremental;
      for (const NodeId id : tree.breadth_first()) {
        const TreeNode& n = tree.node(id);
        incremental.push_back({n.gain_sum, n.cost_sum, n.score, n.value});
      }
      values.update(tree);
      std::size_t i = 0;
      for (const NodeId id : tree.breadth_first()) {
        const TreeNode& n = tree.node(id);
        const std::array<double, 4> whole{n.gain_sum, n.cost_sum, n.score, n.value};
        ASSERT_EQ(incremental[i++], whole) << "node " << id << " in round " << round;
      }
    }
    // Most rounds moved something; some moved nodes held others that moved.
    EXPECT_GT(moves, 150);
  }
}

}  // namespace
}  // namespace ipp::planning
