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
  points_.clear();
  ids_.clear();
  slot_of_.clear();
  tree_ = std::make_unique<Tree>(3, *this, nanoflann::KDTreeSingleIndexAdaptorParams(10));
}

void SpatialIndex::insert(NodeId id, const Eigen::Vector3d& position) {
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
  for (const auto& [slot, squared] : radius_query(point, radius)) {
    if (out.size() >= max_count) break;
    out.push_back(ids_[slot]);
  }
  return out;
}

std::size_t SpatialIndex::count_within(const Eigen::Vector3d& point, double radius) const {
  return radius_query(point, radius).size();
}

}  // namespace ipp::planning

#pragma GCC diagnostic pop
