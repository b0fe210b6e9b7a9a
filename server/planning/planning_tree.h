#pragma once

#include <cstdint>
#include <limits>
#include <vector>

#include "motion_model.h"
#include "spatial_index.h"

namespace ipp::planning {

inline constexpr NodeId kNoNode = std::numeric_limits<NodeId>::max();

// A viewpoint reached by a straight segment from its parent.
struct TreeNode {
  NodeId id = kNoNode;
  NodeId parent = kNoNode;
  std::vector<NodeId> children;
  Pose4 pose;
  double gain = 0.0;  // of the viewpoint at the segment's end
  double cost = 0.0;  // of the segment from the parent
  // Along the path from the root, filled by the value pass.
  double gain_sum = 0.0;
  double cost_sum = 0.0;
  double score = 0.0;
  // Best score in the subtree (the node's value for choosing a branch).
  double value = 0.0;
  // The map changed near it since its gain was computed.
  bool gain_stale = false;
  // How many map updates the planner had taken in when it computed the gain.
  uint64_t gain_update = 0;
  bool alive = false;
};

// The planning tree: nodes with parent and children links and a spatial
// index over their positions. A node's storage slot is used again once the
// node is removed, so that the storage follows the largest the tree has
// been and not the nodes ever added; its id stays unique to it (the slot and how many nodes
// the slot held before), so that ids stay valid for clients across steps.
class PlanningTree {
 public:
  // `kept`: the neighbourhood each node's index entry keeps (see SpatialIndex).
  explicit PlanningTree(const Neighbourhood& kept = {}) : index_(kept) {}

  NodeId reset(const Pose4& root_pose);  // discards everything
  NodeId add(NodeId parent, const Pose4& pose, double gain, double cost);
  // Refuses (false) what would make a cycle: `new_parent` in `node`'s subtree.
  bool reparent(NodeId node, NodeId new_parent, double cost);
  // Makes `node` the root; the old root's other branches stay attached.
  void make_root(NodeId node);
  void remove_subtree(NodeId node);
  // Cuts the links to `node`'s children and returns them; each is then the
  // top of a detached subtree until reparented or removed.
  std::vector<NodeId> release_children(NodeId node);

  bool empty() const { return root_ == kNoNode; }
  NodeId root() const { return root_; }
  const TreeNode& node(NodeId id) const { return nodes_[slot(id)]; }
  TreeNode& node(NodeId id) { return nodes_[slot(id)]; }
  bool contains(NodeId id) const;
  // Numbering of the live nodes for per-node arrays: slot(id) <
  // slot_count(), the largest the tree has been. A slot a removal frees is
  // a hole until the next node added takes it.
  static std::size_t slot(NodeId id) { return (id & kSlotMask) - 1; }
  std::size_t slot_count() const { return nodes_.size(); }
  std::size_t size() const { return index_.size(); }
  const SpatialIndex& index() const { return index_; }

  // True when `ancestor` lies on the path from the root to `node` (or is it).
  bool is_ancestor(NodeId ancestor, NodeId node) const;
  // The root first, then level by level.
  std::vector<NodeId> breadth_first() const;

 private:
  // Ids: the slot plus one in the low bits (no id is 0, the protocol's "no
  // parent"), the slot's earlier occupants above.
  static constexpr int kSlotBits = 32;
  static constexpr NodeId kSlotMask = (NodeId{1} << kSlotBits) - 1;

  void detach(NodeId node);
  void free_slot(TreeNode& node);

  std::vector<TreeNode> nodes_;  // by slot
  // Slots of removed nodes, the next to use last.
  std::vector<std::size_t> free_slots_;
  NodeId root_ = kNoNode;
  SpatialIndex index_;
};

}  // namespace ipp::planning
