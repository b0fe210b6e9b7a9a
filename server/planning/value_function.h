#pragma once

#include <span>

#include "planner_config.h"
#include "planning_tree.h"

namespace ipp::planning {

// How gains and costs along a path make a node's score (paper §V-B):
// linear v(parent) + g - alpha c, exponential v(parent) + g exp(-lambda c)
// (c the node's cost, or the sum of costs along the root path), or global
// normalisation sum(g) / sum(c) along the root path. A node's value
// is the best score in its subtree, which for global normalisation is
// exactly v_GN.
class ValueFunction {
 public:
  explicit ValueFunction(const PlannerConfig& config)
      : kind_(config.value),
        alpha_(config.linear_alpha),
        lambda_(config.exponential_lambda),
        accumulated_discount_(config.exponential_accumulated_cost) {}

  struct PathScore {
    double gain_sum = 0.0;
    double cost_sum = 0.0;
    double score = 0.0;
  };

  // The score a node with `gain` reached at `cost` from `parent` would have.
  PathScore extend(const TreeNode& parent, double gain, double cost) const;

  // Scores top-down, then values bottom-up: one pass over the tree.
  void update(PlanningTree& tree) const;

  // What `update` would make of a tree whose scores and values were current
  // until the `moved` nodes were given new parents, away from `old_parents`:
  // their subtrees are scored again, and the values on the paths from the old
  // and the new parents to the root. The new parents' scores must be current
  // (none lies in a moved subtree), so the work follows the subtrees and the
  // depth rather than the tree.
  void update_moved(PlanningTree& tree, std::span<const NodeId> moved,
                    std::span<const NodeId> old_parents) const;

 private:
  void score(PlanningTree& tree, NodeId id) const;
  // The best of its score and its children's values.
  static void take_value(PlanningTree& tree, NodeId id);

  ValueKind kind_;
  double alpha_;
  double lambda_;
  bool accumulated_discount_;
};

}  // namespace ipp::planning
