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
      out.score = parent.score + gain * std::exp(-lambda_ * cost);
      break;
    case ValueKind::kGlobalNormalization:
      out.score = out.cost_sum > 0.0 ? out.gain_sum / out.cost_sum : 0.0;
      break;
  }
  return out;
}

void ValueFunction::update(PlanningTree& tree) const {
  const auto order = tree.breadth_first();
  if (order.empty()) return;
  TreeNode& root = tree.node(order.front());
  root.gain_sum = root.cost_sum = root.score = 0.0;
  for (std::size_t i = 1; i < order.size(); ++i) {
    TreeNode& n = tree.node(order[i]);
    const auto path = extend(tree.node(n.parent), n.gain, n.cost);
    n.gain_sum = path.gain_sum;
    n.cost_sum = path.cost_sum;
    n.score = path.score;
  }
  for (auto it = order.rbegin(); it != order.rend(); ++it) {
    TreeNode& n = tree.node(*it);
    n.value = n.score;
    for (const NodeId child : n.children) n.value = std::max(n.value, tree.node(child).value);
  }
}

}  // namespace ipp::planning
