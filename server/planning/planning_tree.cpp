#include "planning_tree.h"

#include <algorithm>
#include <functional>

namespace ipp::planning {

NodeId PlanningTree::reset(const Pose4& root_pose) {
  for (TreeNode& node : nodes_) {
    if (node.alive) free_slot(node);
  }
  // The lowest slots first, as in a new tree.
  std::sort(free_slots_.begin(), free_slots_.end(), std::greater<>());
  index_.clear();
  root_ = kNoNode;
  root_ = add(kNoNode, root_pose, 0.0, 0.0);
  return root_;
}

NodeId PlanningTree::add(NodeId parent, const Pose4& pose, double gain, double cost) {
  NodeId id;
  if (free_slots_.empty()) {
    id = nodes_.size() + 1;
    nodes_.emplace_back();
  } else {
    // The slot's next occupant.
    id = nodes_[free_slots_.back()].id + (NodeId{1} << kSlotBits);
    free_slots_.pop_back();
  }
  TreeNode& node = nodes_[slot(id)];
  node = TreeNode{};
  node.id = id;
  node.parent = parent;
  node.pose = pose;
  node.gain = gain;
  node.cost = cost;
  node.alive = true;
  if (parent != kNoNode) this->node(parent).children.push_back(id);
  index_.insert(id, pose.position);
  return id;
}

bool PlanningTree::contains(NodeId id) const {
  const std::size_t s = slot(id);
  return s < nodes_.size() && nodes_[s].alive && nodes_[s].id == id;
}

void PlanningTree::free_slot(TreeNode& node) {
  node.alive = false;
  node.parent = kNoNode;
  // The capacity too: a slot may stay free for long.
  std::vector<NodeId>().swap(node.children);
  free_slots_.push_back(slot(node.id));
}

void PlanningTree::detach(NodeId id) {
  TreeNode& n = node(id);
  if (n.parent == kNoNode) return;
  auto& siblings = node(n.parent).children;
  siblings.erase(std::remove(siblings.begin(), siblings.end(), id), siblings.end());
  n.parent = kNoNode;
}

bool PlanningTree::reparent(NodeId id, NodeId new_parent, double cost) {
  if (is_ancestor(id, new_parent)) return false;
  detach(id);
  node(id).parent = new_parent;
  node(id).cost = cost;
  node(new_parent).children.push_back(id);
  return true;
}

void PlanningTree::make_root(NodeId id) {
  if (id == root_) return;
  // Reverse the links on the path from the old root: each former ancestor
  // hangs from the node that was its child, keeping its other branches.
  std::vector<NodeId> path;
  std::vector<double> costs;
  for (NodeId n = id; n != kNoNode; n = node(n).parent) {
    path.push_back(n);
    costs.push_back(node(n).cost);
  }
  for (std::size_t i = 0; i + 1 < path.size(); ++i) {
    const NodeId child = path[i];
    const NodeId parent = path[i + 1];
    auto& siblings = node(parent).children;
    siblings.erase(std::remove(siblings.begin(), siblings.end(), child), siblings.end());
    node(child).children.push_back(parent);
    node(parent).parent = child;
    // The reversed edge costs what flying back along it costs.
    node(parent).cost = costs[i];
  }
  root_ = id;
  TreeNode& r = node(id);
  r.parent = kNoNode;
  r.gain = r.cost = r.gain_sum = r.cost_sum = r.score = 0.0;
}

void PlanningTree::remove_subtree(NodeId id) {
  detach(id);
  std::vector<NodeId> stack{id};
  while (!stack.empty()) {
    const NodeId n = stack.back();
    stack.pop_back();
    TreeNode& t = node(n);
    stack.insert(stack.end(), t.children.begin(), t.children.end());
    free_slot(t);
    index_.remove(n);
  }
  if (id == root_) root_ = kNoNode;
}

std::vector<NodeId> PlanningTree::release_children(NodeId id) {
  std::vector<NodeId> children = std::move(node(id).children);
  node(id).children.clear();
  for (const NodeId child : children) node(child).parent = kNoNode;
  return children;
}

bool PlanningTree::is_ancestor(NodeId ancestor, NodeId id) const {
  for (NodeId n = id; n != kNoNode; n = node(n).parent) {
    if (n == ancestor) return true;
  }
  return false;
}

std::vector<NodeId> PlanningTree::breadth_first() const {
  std::vector<NodeId> order;
  if (root_ == kNoNode) return order;
  order.push_back(root_);
  for (std::size_t i = 0; i < order.size(); ++i) {
    const auto& children = node(order[i]).children;
    order.insert(order.end(), children.begin(), children.end());
  }
  return order;
}

}  // namespace ipp::planning
