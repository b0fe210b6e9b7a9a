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

// Nearest-neighbour and radius queries over node positions, kept correct
// while nodes come and go (nanoflann's dynamic k-d tree; a moved node is
// removed and inserted again). Removed slots are reclaimed by rebuilding once
// they outnumber the live ones.
class SpatialIndex {
 public:
  SpatialIndex();
  ~SpatialIndex();
  // The k-d tree refers to this object as its dataset.
  SpatialIndex(const SpatialIndex&) = delete;
  SpatialIndex& operator=(const SpatialIndex&) = delete;

  void insert(NodeId id, const Eigen::Vector3d& position);
  void remove(NodeId id);
  void clear();
  std::size_t size() const { return slot_of_.size(); }

  // Builds a static k-d tree of the current nodes that serves within()
  // until the next insert or remove: for passes that query every node
  // (rewiring), where the dynamic index's many sub-trees cost too much.
  void freeze();

  std::optional<NodeId> nearest(const Eigen::Vector3d& point) const;
  // Up to `max_count` nodes within `radius`, nearest first.
  std::vector<NodeId> within(const Eigen::Vector3d& point, double radius,
                             std::size_t max_count) const;
  std::size_t count_within(const Eigen::Vector3d& point, double radius) const;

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

  // The live nodes in one static tree.
  struct Frozen {
    std::vector<Eigen::Vector3d> points;
    std::vector<NodeId> ids;
    std::size_t kdtree_get_point_count() const { return points.size(); }
    double kdtree_get_pt(std::size_t i, std::size_t dim) const { return points[i][dim]; }
    template <class Box>
    bool kdtree_get_bbox(Box&) const {
      return false;
    }
  };
  using StaticTree =
      nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<double, Frozen>, Frozen, 3>;

  void rebuild();
  void thaw();
  std::vector<std::pair<std::size_t, double>> radius_query(const Eigen::Vector3d& point,
                                                           double radius) const;

  std::vector<Eigen::Vector3d> points_;  // by slot
  std::vector<NodeId> ids_;              // by slot
  std::unordered_map<NodeId, std::size_t> slot_of_;
  std::unique_ptr<Tree> tree_;
  std::unique_ptr<Frozen> frozen_;
  std::unique_ptr<StaticTree> static_tree_;
};

}  // namespace ipp::planning
