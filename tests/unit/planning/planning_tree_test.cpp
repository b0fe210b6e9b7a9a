#include "planning/planning_tree.h"
#include "support/tree_checks.h"

#include <gtest/gtest.h>

#include <random>
#include <set>
#include <vector>

namespace ipp::planning {
namespace {

TEST(PlanningTree, MakeRootKeepsEveryNodeAndReversesThePath) {
  PlanningTree tree;
  testing::fill_random(tree, 5, 200);
  const std::size_t before = tree.size();
  std::mt19937 rng(1);
  for (int i = 0; i < 50; ++i) {
    const auto order = tree.breadth_first();
    const NodeId next = order[rng() % order.size()];
    // The path from the old root, with each edge's cost.
    std::vector<NodeId> path;
    std::vector<double> costs;
    for (NodeId n = next; n != kNoNode; n = tree.node(n).parent) {
      path.push_back(n);
      costs.push_back(tree.node(n).cost);
    }
    tree.make_root(next);
    EXPECT_EQ(tree.size(), before);
    testing::expect_valid_tree(tree);
    EXPECT_EQ(tree.root(), next);
    EXPECT_EQ(tree.node(next).gain, 0.0);
    EXPECT_EQ(tree.node(next).cost, 0.0);
    // Each former ancestor now hangs from the node that was its child, over
    // the edge it had to it.
    for (std::size_t k = 0; k + 1 < path.size(); ++k) {
      EXPECT_EQ(tree.node(path[k + 1]).parent, path[k]);
      EXPECT_EQ(tree.node(path[k + 1]).cost, costs[k]);
    }
  }
}

TEST(PlanningTree, ReparentRefusesCycles) {
  PlanningTree tree;
  const NodeId root = tree.reset({});
  const NodeId a = tree.add(root, {}, 1, 1);
  const NodeId b = tree.add(a, {}, 1, 1);
  EXPECT_FALSE(tree.reparent(a, b, 1.0));
  EXPECT_EQ(tree.node(a).parent, root) << "a refused reparent changes nothing";
  EXPECT_TRUE(tree.reparent(b, root, 2.0));
  EXPECT_EQ(tree.node(b).parent, root);
  EXPECT_TRUE(tree.node(a).children.empty());
  tree.remove_subtree(a);
  EXPECT_FALSE(tree.contains(a));
  EXPECT_EQ(tree.size(), 2u);
}

// A planner that keeps expanding and pruning for hours must not keep a slot
// for every node it ever added, nor hand out an id twice.
TEST(PlanningTree, StorageFollowsTheTreeNotTheNodesEverAdded) {
  PlanningTree tree;
  testing::fill_random(tree, 7, 50);
  std::mt19937 rng(2);
  std::set<NodeId> handed_out;
  for (const NodeId id : tree.breadth_first()) handed_out.insert(id);
  std::vector<NodeId> removed;
  for (int round = 0; round < 200; ++round) {
    auto order = tree.breadth_first();
    for (int i = 0; i < 10; ++i) {
      const NodeId parent = order[rng() % order.size()];
      const NodeId id = tree.add(parent, {Eigen::Vector3d::Random(), 0.0}, 1.0, 1.0);
      EXPECT_TRUE(handed_out.insert(id).second) << "id " << id << " handed out twice";
      order.push_back(id);
    }
    // Prune leaves until the tree is back to its size.
    while (tree.size() > 51) {
      order = tree.breadth_first();
      const NodeId leaf = order.back();
      tree.remove_subtree(leaf);
      removed.push_back(leaf);
    }
    testing::expect_valid_tree(tree);
  }
  EXPECT_EQ(removed.size(), 2000u);
  EXPECT_LE(tree.slot_count(), 61u) << "at most the largest the tree has been";
  for (const NodeId id : removed) EXPECT_FALSE(tree.contains(id)) << id;
  for (const NodeId id : tree.breadth_first()) {
    EXPECT_TRUE(tree.contains(id));
    EXPECT_EQ(tree.node(id).id, id);
    EXPECT_LT(tree.slot(id), tree.slot_count());
  }
}

TEST(PlanningTree, AResetTreeTakesTheSlotsAgainUnderNewIds) {
  PlanningTree tree;
  testing::fill_random(tree, 3, 100);
  const auto before = tree.breadth_first();
  const NodeId root = tree.reset({});
  EXPECT_EQ(tree.size(), 1u);
  EXPECT_EQ(tree.slot(root), 0u) << "the lowest slot first, as in a new tree";
  for (const NodeId id : before) EXPECT_FALSE(tree.contains(id)) << id;
  testing::fill_random(tree, 4, 100);
  EXPECT_EQ(tree.slot_count(), 101u);
  const std::set<NodeId> old_ids(before.begin(), before.end());
  for (const NodeId id : tree.breadth_first()) EXPECT_FALSE(old_ids.contains(id)) << id;
}

}  // namespace
}  // namespace ipp::planning
