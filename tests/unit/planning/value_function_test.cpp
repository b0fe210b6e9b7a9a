#include "planning/value_function.h"
#include "support/tree_checks.h"

#include <gtest/gtest.h>

#include <cmath>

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
}

}  // namespace
}  // namespace ipp::planning
