#pragma once

#include "planner_config.h"
#include "planning_tree.h"

namespace ipp::planning {

// How gains and costs along a path make a node's score (paper §V-B):
// linear v(parent) + g - alpha c, exponential v(parent) + g exp(-lambda c),
// or global normalisation sum(g) / sum(c) along the root path. A node's value
// is the best score in its subtree, which for global normalisation is
// exactly v_GN.
class ValueFunction {
 public:
  explicit ValueFunction(const PlannerConfig& config)
      : kind_(config.value), alpha_(config.linear_alpha), lambda_(config.exponential_lambda) {}

  struct PathScore {
    double gain_sum = 0.0;
    double cost_sum = 0.0;
    double score = 0.0;
  };

  // The score a node with `gain` reached at `cost` from `parent` would have.
  PathScore extend(const TreeNode& parent, double gain, double cost) const;

  // Scores top-down, then values bottom-up: one pass over the tree.
  void update(PlanningTree& tree) const;

 private:
  ValueKind kind_;
  double alpha_;
  double lambda_;
};

}  // namespace ipp::planning
