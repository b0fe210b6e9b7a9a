#include "planning/value_function.h"
#include "support/tree_checks.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <set>

namespace ipp::planning {
namespace {

// A random tree with random gains and costs.
void fill_random(PlanningTree& tree, unsigned seed, int size) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::vector<NodeId> ids{tree.reset({})};
  for (int i = 0; i < size; ++i) {
    const NodeId parent = ids[rng() % ids.size()];
    ids.push_back(tree.add(parent, {Eigen::Vector3d(unit(rng), unit(rng), unit(rng)), 0.0},
                           10 * unit(rng), 0.1 + unit(rng)));
  }
}

TEST(ValueFunction, GlobalNormalisationMatchesItsDefinition) {
  PlannerConfig config;
  config.value = ValueKind::kGlobalNormalization;
  PlanningTree tree;
  fill_random(tree, 3, 300);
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
}

TEST(PlanningTree, MakeRootKeepsEveryNodeAndReversesThePath) {
  PlanningTree tree;
  fill_random(tree, 5, 200);
  const std::size_t before = tree.size();
  std::mt19937 rng(1);
  for (int i = 0; i < 50; ++i) {
    const auto order = tree.breadth_first();
    tree.make_root(order[rng() % order.size()]);
    EXPECT_EQ(tree.size(), before);
    testing::expect_valid_tree(tree);
    EXPECT_EQ(tree.node(tree.root()).gain, 0.0);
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

}  // namespace
}  // namespace ipp::planning
