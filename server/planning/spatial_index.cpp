// nanoflann's dynamic index copies a partly initialised base class; GCC 12
// warns about it inside the library's own code.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#include "spatial_index.h"

#include <algorithm>

namespace ipp::planning {

SpatialIndex::SpatialIndex() {
  clear();
}
SpatialIndex::~SpatialIndex() = default;

void SpatialIndex::clear() {
  thaw();
  points_.clear();
  ids_.clear();
  slot_of_.clear();
  tree_ = std::make_unique<Tree>(3, *this, nanoflann::KDTreeSingleIndexAdaptorParams(10));
}

void SpatialIndex::thaw() {
  static_tree_.reset();
  frozen_.reset();
}

void SpatialIndex::freeze() {
  thaw();
  frozen_ = std::make_unique<Frozen>();
  std::vector<std::pair<NodeId, std::size_t>> live(slot_of_.begin(), slot_of_.end());
  std::sort(live.begin(), live.end());
  for (const auto& [id, slot] : live) {
    frozen_->ids.push_back(id);
    frozen_->points.push_back(points_[slot]);
  }
  static_tree_ =
      std::make_unique<StaticTree>(3, *frozen_, nanoflann::KDTreeSingleIndexAdaptorParams(10));
  static_tree_->buildIndex();
}

void SpatialIndex::insert(NodeId id, const Eigen::Vector3d& position) {
  thaw();
  if (slot_of_.contains(id)) remove(id);
  const std::size_t slot = points_.size();
  points_.push_back(position);
  ids_.push_back(id);
  slot_of_[id] = slot;
  tree_->addPoints(slot, slot);
}

void SpatialIndex::remove(NodeId id) {
  const auto it = slot_of_.find(id);
  if (it == slot_of_.end()) return;
  thaw();
  tree_->removePoint(it->second);
  slot_of_.erase(it);
  if (points_.size() > 2 * slot_of_.size() + 1000) rebuild();
}

void SpatialIndex::rebuild() {
  std::vector<std::pair<NodeId, Eigen::Vector3d>> live;
  live.reserve(slot_of_.size());
  for (const auto& [id, slot] : slot_of_) live.emplace_back(id, points_[slot]);
  // Slot order follows ids so that the rebuilt index does not depend on
  // hash-map iteration order.
  std::sort(live.begin(), live.end(),
            [](const auto& a, const auto& b) { return a.first < b.first; });
  clear();
  for (const auto& [id, position] : live) insert(id, position);
}

std::optional<NodeId> SpatialIndex::nearest(const Eigen::Vector3d& point) const {
  if (slot_of_.empty()) return std::nullopt;
  std::size_t slot = 0;
  double distance = 0.0;
  nanoflann::KNNResultSet<double> result(1);
  result.init(&slot, &distance);
  tree_->findNeighbors(result, point.data(), nanoflann::SearchParams());
  return ids_[slot];
}

std::vector<std::pair<std::size_t, double>> SpatialIndex::radius_query(const Eigen::Vector3d& point,
                                                                       double radius) const {
  std::vector<std::pair<std::size_t, double>> matches;
  nanoflann::RadiusResultSet<double, std::size_t> result(radius * radius, matches);
  tree_->findNeighbors(result, point.data(), nanoflann::SearchParams());
  // Ties broken by slot so that results never depend on traversal order.
  std::sort(matches.begin(), matches.end(), [](const auto& a, const auto& b) {
    return a.second != b.second ? a.second < b.second : a.first < b.first;
  });
  return matches;
}

std::vector<NodeId> SpatialIndex::within(const Eigen::Vector3d& point, double radius,
                                         std::size_t max_count) const {
  std::vector<NodeId> out;
  if (static_tree_ && max_count < frozen_->ids.size()) {
    std::vector<std::size_t> slots(max_count);
    std::vector<double> squared(max_count);
    nanoflann::KNNResultSet<double> result(max_count);
    result.init(slots.data(), squared.data());
    static_tree_->findNeighbors(result, point.data(), nanoflann::SearchParams());
    std::vector<std::pair<double, std::size_t>> found;
    for (std::size_t i = 0; i < result.size(); ++i) {
      if (squared[i] <= radius * radius) found.emplace_back(squared[i], slots[i]);
    }
    std::sort(found.begin(), found.end());
    for (const auto& [d, slot] : found) out.push_back(frozen_->ids[slot]);
    return out;
  }
  if (max_count < slot_of_.size()) {
    // The k nearest, cut at the radius: cheaper than every node in the
    // radius when the tree is dense.
    std::vector<std::size_t> slots(max_count);
    std::vector<double> squared(max_count);
    nanoflann::KNNResultSet<double> result(max_count);
    result.init(slots.data(), squared.data());
    tree_->findNeighbors(result, point.data(), nanoflann::SearchParams());
    std::vector<std::pair<double, std::size_t>> found;
    for (std::size_t i = 0; i < result.size(); ++i) {
      if (squared[i] <= radius * radius) found.emplace_back(squared[i], slots[i]);
    }
    std::sort(found.begin(), found.end());
    for (const auto& [d, slot] : found) out.push_back(ids_[slot]);
    return out;
  }
  for (const auto& [slot, squared] : radius_query(point, radius)) out.push_back(ids_[slot]);
  return out;
}

std::size_t SpatialIndex::count_within(const Eigen::Vector3d& point, double radius) const {
  return radius_query(point, radius).size();
}

}  // namespace ipp::planning

#pragma GCC diagnostic pop
