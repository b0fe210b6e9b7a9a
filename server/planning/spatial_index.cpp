// nanoflann's dynamic index copies a partly initialised base class; GCC 12
// warns about it inside the library's own code.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#include "spatial_index.h"

#include <algorithm>

namespace ipp::planning {
namespace {

// The squared distance up to which a node counts as within a radius: the
// radius itself included, and a rounding error beyond it (a node an edge of
// the greatest length away, its end reached by summed steps, lies a few ulps
// further).
double squared_reach(double radius) {
  constexpr double kRounding = 1e-9;
  return radius * radius * (1.0 + kRounding);
}

}  // namespace

SpatialIndex::SpatialIndex(const Neighbourhood& kept) : kept_(kept) {
  clear();
}
SpatialIndex::~SpatialIndex() = default;

void SpatialIndex::clear() {
  reset_points();
  slot_of_.clear();
  neighbourhoods_.clear();
}

void SpatialIndex::reset_points() {
  points_.clear();
  ids_.clear();
  tree_ = std::make_unique<Tree>(3, *this, nanoflann::KDTreeSingleIndexAdaptorParams(10));
}

void SpatialIndex::add_point(NodeId id, const Eigen::Vector3d& position) {
  const std::size_t slot = points_.size();
  points_.push_back(position);
  ids_.push_back(id);
  slot_of_[id] = slot;
  tree_->addPoints(slot, slot);
}

void SpatialIndex::insert(NodeId id, const Eigen::Vector3d& position) {
  if (slot_of_.contains(id)) remove(id);
  add_point(id, position);
  if (kept_.count == 0) return;
  auto& own = neighbourhoods_[id];
  for (const auto& [squared, other] : radius_query(position, kept_.radius)) {
    if (own.size() < kept_.count) own.push_back(other);
    if (other != id) offer(other, id, squared);
  }
}

void SpatialIndex::offer(NodeId id, NodeId candidate, double squared) {
  auto& list = neighbourhoods_.at(id);
  const Eigen::Vector3d& centre = position(id);
  const auto ranks_before = [&](NodeId member) {
    const double d = (position(member) - centre).squaredNorm();
    return std::pair(squared, candidate) < std::pair(d, member);
  };
  const auto place = std::find_if(list.begin(), list.end(), ranks_before);
  if (place == list.end() && list.size() >= kept_.count) return;
  list.insert(place, candidate);
  if (list.size() > kept_.count) list.pop_back();
}

void SpatialIndex::refill(NodeId id) {
  auto& list = neighbourhoods_.at(id);
  list.clear();
  for (const auto& [squared, other] : radius_query(position(id), kept_.radius)) {
    if (list.size() == kept_.count) break;
    list.push_back(other);
  }
}

void SpatialIndex::remove(NodeId id) {
  const auto it = slot_of_.find(id);
  if (it == slot_of_.end()) return;
  const Eigen::Vector3d where = points_[it->second];
  tree_->removePoint(it->second);
  slot_of_.erase(it);
  if (kept_.count > 0) {
    neighbourhoods_.erase(id);
    // Only nodes within the radius can have held it.
    for (const auto& [squared, other] : radius_query(where, kept_.radius)) {
      const auto& list = neighbourhoods_.at(other);
      if (std::find(list.begin(), list.end(), id) != list.end()) refill(other);
    }
  }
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
  reset_points();
  for (const auto& [id, position] : live) add_point(id, position);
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

SpatialIndex::Ranked SpatialIndex::radius_query(const Eigen::Vector3d& point, double radius) const {
  std::vector<std::pair<std::size_t, double>> matches;
  nanoflann::RadiusResultSet<double, std::size_t> result(squared_reach(radius), matches);
  tree_->findNeighbors(result, point.data(), nanoflann::SearchParams());
  Ranked ranked;
  ranked.reserve(matches.size());
  for (const auto& [slot, squared] : matches) ranked.emplace_back(squared, ids_[slot]);
  // Ties broken by id so that results never depend on traversal order.
  std::sort(ranked.begin(), ranked.end());
  return ranked;
}

std::vector<NodeId> SpatialIndex::within(const Eigen::Vector3d& point, double radius,
                                         std::size_t max_count) const {
  Ranked ranked;
  if (max_count < slot_of_.size()) {
    // The k nearest, cut at the radius: cheaper than every node in the
    // radius when the tree is dense.
    std::vector<std::size_t> slots(max_count);
    std::vector<double> squared(max_count);
    nanoflann::KNNResultSet<double> result(max_count);
    result.init(slots.data(), squared.data());
    tree_->findNeighbors(result, point.data(), nanoflann::SearchParams());
    for (std::size_t i = 0; i < result.size(); ++i) {
      if (squared[i] <= squared_reach(radius)) ranked.emplace_back(squared[i], ids_[slots[i]]);
    }
    std::sort(ranked.begin(), ranked.end());
  } else {
    ranked = radius_query(point, radius);
  }
  std::vector<NodeId> out;
  out.reserve(ranked.size());
  for (const auto& [squared, id] : ranked) out.push_back(id);
  return out;
}

std::size_t SpatialIndex::count_within(const Eigen::Vector3d& point, double radius) const {
  return radius_query(point, radius).size();
}

}  // namespace ipp::planning

#pragma GCC diagnostic pop
