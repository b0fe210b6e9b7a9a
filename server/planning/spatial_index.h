#pragma once

#include <Eigen/Core>
#include <nanoflann.hpp>

#include <cstdint>
#include <memory>
#include <optional>
#include <unordered_map>
#include <vector>

namespace ipp::planning {

using NodeId = uint64_t;

// What every node's neighbourhood holds: up to `count` nodes within
// `radius` of it (itself included), nearest first, ties by id.
struct Neighbourhood {
  double radius = 0.0;
  std::size_t count = 0;  // 0 keeps none
};

// Nearest-neighbour and radius queries over node positions, kept correct
// while nodes come and go (nanoflann's dynamic k-d tree; a moved node is
// removed and inserted again). Removed slots are reclaimed by rebuilding once
// they outnumber the live ones. Each node's neighbourhood is kept current
// as nodes come and go, so that passes over every node (rewiring) need no
// query at all.
class SpatialIndex {
 public:
  explicit SpatialIndex(const Neighbourhood& kept = {});
  ~SpatialIndex();
  // The k-d tree refers to this object as its dataset.
  SpatialIndex(const SpatialIndex&) = delete;
  SpatialIndex& operator=(const SpatialIndex&) = delete;

  void insert(NodeId id, const Eigen::Vector3d& position);
  void remove(NodeId id);
  void clear();
  std::size_t size() const { return slot_of_.size(); }

  std::optional<NodeId> nearest(const Eigen::Vector3d& point) const;
  // Up to `max_count` nodes within `radius`, nearest first, ties by id.
  std::vector<NodeId> within(const Eigen::Vector3d& point, double radius,
                             std::size_t max_count) const;
  std::size_t count_within(const Eigen::Vector3d& point, double radius) const;
  // The kept neighbourhood of a node in the index: what within() at its
  // position with the kept radius and count returns.
  const std::vector<NodeId>& neighbourhood(NodeId id) const { return neighbourhoods_.at(id); }

  // nanoflann's dataset interface.
  std::size_t kdtree_get_point_count() const { return points_.size(); }
  double kdtree_get_pt(std::size_t slot, std::size_t dim) const { return points_[slot][dim]; }
  template <class Box>
  bool kdtree_get_bbox(Box&) const {
    return false;
  }

 private:
  using Tree =
      nanoflann::KDTreeSingleIndexDynamicAdaptor<nanoflann::L2_Simple_Adaptor<double, SpatialIndex>,
                                                 SpatialIndex, 3>;
  // (squared distance, id), nearest first.
  using Ranked = std::vector<std::pair<double, NodeId>>;

  void add_point(NodeId id, const Eigen::Vector3d& position);
  void reset_points();
  void rebuild();
  Ranked radius_query(const Eigen::Vector3d& point, double radius) const;
  const Eigen::Vector3d& position(NodeId id) const { return points_[slot_of_.at(id)]; }
  // Puts `candidate`, `squared` away, into `id`'s neighbourhood if it ranks.
  void offer(NodeId id, NodeId candidate, double squared);
  void refill(NodeId id);

  Neighbourhood kept_;
  std::vector<Eigen::Vector3d> points_;  // by slot
  std::vector<NodeId> ids_;              // by slot
  std::unordered_map<NodeId, std::size_t> slot_of_;
  std::unordered_map<NodeId, std::vector<NodeId>> neighbourhoods_;
  std::unique_ptr<Tree> tree_;
};

}  // namespace ipp::planning
