#include "value_function.h"

#include <algorithm>
#include <cmath>

namespace ipp::planning {

ValueFunction::PathScore ValueFunction::extend(const TreeNode& parent, double gain,
                                               double cost) const {
  PathScore out;
  out.gain_sum = parent.gain_sum + gain;
  out.cost_sum = parent.cost_sum + cost;
  switch (kind_) {
    case ValueKind::kLinear:
      out.score = parent.score + gain - alpha_ * cost;
      break;
    case ValueKind::kExponential:
      out.score =
          parent.score + gain * std::exp(-lambda_ * (accumulated_discount_ ? out.cost_sum : cost));
      break;
    case ValueKind::kGlobalNormalization:
      out.score = out.cost_sum > 0.0 ? out.gain_sum / out.cost_sum : 0.0;
      break;
  }
  return out;
}

void ValueFunction::score(PlanningTree& tree, NodeId id) const {
  TreeNode& n = tree.node(id);
  const auto path = extend(tree.node(n.parent), n.gain, n.cost);
  n.gain_sum = path.gain_sum;
  n.cost_sum = path.cost_sum;
  n.score = path.score;
}

void ValueFunction::take_value(PlanningTree& tree, NodeId id) {
  TreeNode& n = tree.node(id);
  n.value = n.score;
  for (const NodeId child : n.children) n.value = std::max(n.value, tree.node(child).value);
}

void ValueFunction::update(PlanningTree& tree) const {
  const auto order = tree.breadth_first();
  if (order.empty()) return;
  TreeNode& root = tree.node(order.front());
  root.gain_sum = root.cost_sum = root.score = 0.0;
  for (std::size_t i = 1; i < order.size(); ++i) score(tree, order[i]);
  for (auto it = order.rbegin(); it != order.rend(); ++it) take_value(tree, *it);
}

void ValueFunction::update_moved(PlanningTree& tree, std::span<const NodeId> moved,
                                 std::span<const NodeId> old_parents) const {
  std::vector<NodeId> subtree;
  for (const NodeId top : moved) {
    subtree.assign(1, top);
    for (std::size_t i = 0; i < subtree.size(); ++i) {
      score(tree, subtree[i]);
      const auto& children = tree.node(subtree[i]).children;
      subtree.insert(subtree.end(), children.begin(), children.end());
    }
    for (auto it = subtree.rbegin(); it != subtree.rend(); ++it) take_value(tree, *it);
  }
  // Each path bottom-up for as long as values change: every change is then
  // taken in by the parent after it, so that each node ends with the best of
  // its score and its children's final values, as a whole pass leaves it.
  const auto take_values_above = [&](NodeId id) {
    for (NodeId n = id; n != kNoNode; n = tree.node(n).parent) {
      const double before = tree.node(n).value;
      take_value(tree, n);
      if (tree.node(n).value == before) break;
    }
  };
  for (const NodeId parent : old_parents) take_values_above(parent);
  for (const NodeId top : moved) take_values_above(tree.node(top).parent);
}

}  // namespace ipp::planning
