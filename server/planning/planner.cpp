#include "planner.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <optional>

namespace ipp::planning {
namespace {

// Extensions shorter than this add nothing worth a node.
constexpr double kMinExtensionM = 0.1;
constexpr double kScoreEpsilon = 1e-9;

using Clock = std::chrono::steady_clock;

}  // namespace

Planner::Planner(const PlannerConfig& config, const map::TsdfLayer& tsdf,
                 const map::DistanceField& distance_field, const PlanningSpace& space,
                 uint64_t seed)
    : config_(config),
      tsdf_(tsdf),
      distance_field_(distance_field),
      space_(space),
      motion_(config),
      values_(config),
      gain_(make_gain(config)),
      evaluator_(tsdf, *gain_, space.view, space.horizontal_fov_rad),
      rng_(seed),
      tree_(Neighbourhood{config.max_edge_length_m, config.max_parent_candidates}) {}

void Planner::start(const Pose4& pose) {
  tree_.reset(pose);
  changes_checked_ = distance_field_.changes().latest();
  update_values();
}

bool Planner::inside_bounds(const Eigen::Vector3d& p) const {
  return (p.array() >= space_.bounds_min.array()).all() &&
         (p.array() <= space_.bounds_max.array()).all();
}

bool Planner::point_is_free(const Eigen::Vector3d& p) const {
  // Never in an obstacle, even with no collision radius.
  const double distance = distance_field_.distance(p);
  return inside_bounds(p) && distance > 0.0 && distance >= config_.collision_radius_m;
}

ClearanceRule Planner::clearance_rule() const {
  return ClearanceRule(config_.collision_radius_m, distance_field_.grid().voxel_size() / 2.0);
}

bool Planner::segment_is_free(const Eigen::Vector3d& from, const Eigen::Vector3d& to) const {
  // Sphere tracing: a point at distance d leaves d - floor to the next point
  // that could break the rule, less a voxel's diagonal: the field holds the
  // distances of voxel centres, and the two points' centres may lie up to
  // half a diagonal from each point. Never more than the check step apart
  // otherwise.
  const double length = (to - from).norm();
  const Eigen::Vector3d direction =
      length > 0 ? Eigen::Vector3d((to - from) / length) : Eigen::Vector3d::Zero();
  const double slack = std::sqrt(3.0) * distance_field_.grid().voxel_size();
  // The bounds are a box: with its end inside, a segment's points outside
  // are the way in of a vehicle outside them (taken off below the floor, or
  // drifted out), which must be able to come back.
  if (!inside_bounds(to)) return false;
  ClearanceRule rule = clearance_rule();
  double s = 0.0;
  for (;;) {
    const Eigen::Vector3d p = from + direction * std::min(s, length);
    const double distance = distance_field_.distance(p);
    if (!rule.admits(distance)) return false;
    if (s >= length) return distance >= config_.collision_radius_m;
    s += std::max(config_.collision_check_step_m, distance - rule.floor() - slack);
  }
}

template <typename Distribution>
Eigen::Vector3d Planner::random_vector(Distribution& distribution) {
  // In a fixed order, z first: the order in which a constructor's arguments
  // are evaluated is the compiler's choice, so the same seed could grow
  // another tree built elsewhere. z first is GCC's, which the figures so far
  // were measured with.
  const double z = distribution(rng_);
  const double y = distribution(rng_);
  const double x = distribution(rng_);
  return {x, y, z};
}

Eigen::Vector3d Planner::sample_point() {
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const Eigen::Vector3d vehicle = tree_.node(tree_.root()).pose.position;
  if (config_.local_sampling &&
      tree_.index().count_within(vehicle, config_.local_sampling_radius_m) <
          config_.local_sampling_count) {
    ++counters_["local_samples"];
    std::normal_distribution<double> normal;
    const Eigen::Vector3d direction = random_vector(normal).normalized();
    return vehicle + direction * config_.local_sampling_radius_m * std::cbrt(unit(rng_));
  }
  ++counters_["global_samples"];
  Eigen::Vector3d low = space_.bounds_min;
  Eigen::Vector3d high = space_.bounds_max;
  if (config_.global_sampling_margin_m > 0.0) {
    const Eigen::Vector3d margin = Eigen::Vector3d::Constant(config_.global_sampling_margin_m);
    low = low.cwiseMax(tree_min_ - margin);
    high = high.cwiseMin(tree_max_ + margin);
  }
  return low + (high - low).cwiseProduct(random_vector(unit));
}

void Planner::measure_tree_extent() {
  // Only sampling near the tree needs it: a pass over every node per budget.
  if (config_.global_sampling_margin_m <= 0.0) return;
  tree_min_ = tree_max_ = tree_.node(tree_.root()).pose.position;
  for (const NodeId id : tree_.breadth_first()) include_in_extent(tree_.node(id).pose.position);
}

void Planner::include_in_extent(const Eigen::Vector3d& position) {
  tree_min_ = tree_min_.cwiseMin(position);
  tree_max_ = tree_max_.cwiseMax(position);
}

NodeId Planner::best_parent(const Pose4& pose, double gain, const std::vector<NodeId>& candidates,
                            const Excluded& excluded, double* cost, double must_beat) const {
  // Scores are cheap and collision checks are not: check candidates best
  // first and stop at the first feasible one.
  struct Candidate {
    double score;
    double cost;
    NodeId id;
  };
  std::vector<Candidate> ranked;
  for (const NodeId id : candidates) {
    const TreeNode& parent = tree_.node(id);
    const double cost_from_parent = edge_cost(parent.pose, pose);
    const double score = values_.extend(parent, gain, cost_from_parent).score;
    if (score <= must_beat) continue;
    // Exclusion may walk the tree, which costs more than scoring: only for
    // candidates that would be chosen.
    if (excluded && excluded(id)) continue;
    ranked.push_back({score, cost_from_parent, id});
  }
  std::sort(ranked.begin(), ranked.end(), [](const Candidate& a, const Candidate& b) {
    return a.score != b.score ? a.score > b.score : a.id < b.id;
  });
  for (const auto& candidate : ranked) {
    if (!segment_is_free(tree_.node(candidate.id).pose.position, pose.position)) continue;
    *cost = candidate.cost;
    return candidate.id;
  }
  return kNoNode;
}

std::optional<Planner::Extension> Planner::extension_towards(const Eigen::Vector3d& sample) const {
  const NodeId nearest = *tree_.index().nearest(sample);
  const Eigen::Vector3d from = tree_.node(nearest).pose.position;
  const Eigen::Vector3d offset = sample - from;
  const double length = std::min(offset.norm(), config_.max_edge_length_m);
  if (length < kMinExtensionM) return std::nullopt;
  const Eigen::Vector3d direction = offset.normalized();
  // Extend until the next step would break the clearance rule, and end at the
  // last step clear of the collision radius by the margin too.
  const double node_clearance = config_.collision_radius_m + config_.node_clearance_margin_m;
  ClearanceRule rule = clearance_rule();
  if (!rule.admits(distance_field_.distance(from))) return std::nullopt;
  double reach = 0.0;
  // From a root outside the bounds, on into them (segment_is_free).
  bool entered = inside_bounds(from);
  // Steps counted rather than summed, and the last at the length: a sum of
  // steps lands a rounding error past it, out of reach of the node it grew
  // from (SpatialIndex::within).
  const double step = config_.collision_check_step_m;
  for (int k = 1; (k - 1) * step < length; ++k) {
    const double s = std::min(k * step, length);
    const Eigen::Vector3d p = from + direction * s;
    const bool inside = inside_bounds(p);
    if (entered && !inside) break;
    entered = entered || inside;
    const double clearance = distance_field_.distance(p);
    if (!rule.admits(clearance)) break;
    if (inside && clearance >= node_clearance) reach = s;
  }
  if (reach < kMinExtensionM) return std::nullopt;
  // The steps above read other voxels than the check every edge of the tree
  // is held to, which may find a corner they passed between: the node would
  // hang from its nearest by an edge that check refuses, and the vehicle
  // could be sent along it.
  if (!segment_is_free(from, from + direction * reach)) return std::nullopt;
  return Extension{nearest, direction, reach};
}

std::optional<Planner::Extension> Planner::find_extension() {
  for (uint32_t attempt = 0; attempt < config_.sample_attempts; ++attempt) {
    if (auto extension = extension_towards(sample_point())) return extension;
    ++counters_["expansions_rejected"];
  }
  return std::nullopt;
}

bool Planner::expand_once() {
  if (tree_.size() >= config_.max_tree_nodes) return false;
  const auto extension = find_extension();
  if (!extension) return false;
  const NodeId nearest = extension->from;
  const Eigen::Vector3d from = tree_.node(nearest).pose.position;
  const Eigen::Vector3d& direction = extension->direction;
  const double reach = extension->reach;
  const Eigen::Vector3d end = from + direction * reach;
  const ViewpointGain view = evaluator_.evaluate(end, direction.head<2>().norm() > 1e-6
                                                          ? std::atan2(direction.y(), direction.x())
                                                          : tree_.node(nearest).pose.yaw);
  const Pose4 pose{end, view.yaw};
  double cost = 0.0;
  NodeId parent = nearest;
  if (config_.rewiring) {
    parent = best_parent(
        pose, view.gain,
        tree_.index().within(end, config_.max_edge_length_m, config_.max_parent_candidates),
        nullptr, &cost);
    if (parent == kNoNode) parent = nearest;
  }
  if (parent == nearest) cost = edge_cost(tree_.node(nearest).pose, pose);
  const NodeId id = tree_.add(parent, pose, view.gain, cost);
  include_in_extent(end);
  TreeNode& node = tree_.node(id);
  node.gain_update = updates_;
  const auto path = values_.extend(tree_.node(parent), view.gain, cost);
  node.gain_sum = path.gain_sum;
  node.cost_sum = path.cost_sum;
  node.score = node.value = path.score;
  for (NodeId n = parent; n != kNoNode; n = tree_.node(n).parent) {
    tree_.node(n).value = std::max(tree_.node(n).value, node.value);
  }
  ++counters_["expansions"];
  if (config_.rewiring) rewire_towards(id);
  return true;
}

void Planner::rewire_towards(NodeId id) {
  const TreeNode& hub = tree_.node(id);
  std::vector<NodeId> moved;
  std::vector<NodeId> old_parents;
  for (const NodeId neighbour : tree_.index().neighbourhood(id)) {
    if (neighbour == tree_.root() || tree_.is_ancestor(neighbour, id)) continue;
    TreeNode& n = tree_.node(neighbour);
    if (n.parent == id) continue;
    const double cost = edge_cost(hub.pose, n.pose);
    if (values_.extend(hub, n.gain, cost).score <= n.score + kScoreEpsilon) continue;
    if (!segment_is_free(hub.pose.position, n.pose.position)) continue;
    const NodeId old_parent = n.parent;
    if (!tree_.reparent(neighbour, id, cost)) continue;
    moved.push_back(neighbour);
    old_parents.push_back(old_parent);
    ++counters_["rewires"];
  }
  if (moved.empty()) return;
  // A pass over the whole tree after every expansion that rewired would make
  // growing a tree quadratic in its size.
  values_.update_moved(tree_, moved, old_parents);
}

void Planner::rewire_all() {
  // Subtrees as depth-first intervals, labelled once: walking up a deep tree
  // for every candidate would make the pass quadratic. Labels go stale as
  // the pass reparents; a final walk before each reparent keeps it exact.
  const auto order = tree_.breadth_first();
  std::vector<std::pair<std::size_t, std::size_t>> interval(tree_.slot_count());
  std::size_t clock = 0;
  std::vector<std::pair<NodeId, bool>> stack{{tree_.root(), false}};
  while (!stack.empty()) {
    const auto [id, done] = stack.back();
    stack.pop_back();
    if (done) {
      interval[tree_.slot(id)].second = clock++;
      continue;
    }
    interval[tree_.slot(id)].first = clock++;
    stack.emplace_back(id, true);
    for (const NodeId child : tree_.node(id).children) stack.emplace_back(child, false);
  }
  for (const NodeId id : order) {
    if (id == tree_.root() || !tree_.contains(id)) continue;
    TreeNode& n = tree_.node(id);
    // The parent came earlier in the pass: score this node through it as it
    // is now, so that only a truly better parent wins.
    const auto current = values_.extend(tree_.node(n.parent), n.gain, n.cost);
    n.gain_sum = current.gain_sum;
    n.cost_sum = current.cost_sum;
    n.score = current.score;
    const auto own = interval[tree_.slot(id)];
    const Excluded labelled_subtree = [&](NodeId candidate) {
      const auto& other = interval[tree_.slot(candidate)];
      return other.first >= own.first && other.second <= own.second;
    };
    double cost = 0.0;
    const NodeId parent = best_parent(n.pose, n.gain, tree_.index().neighbourhood(id),
                                      labelled_subtree, &cost, n.score + kScoreEpsilon);
    if (parent == kNoNode || parent == n.parent || !tree_.reparent(id, parent, cost)) continue;
    // Keep this node's score current for the nodes after it in the pass.
    const auto path = values_.extend(tree_.node(parent), n.gain, cost);
    n.gain_sum = path.gain_sum;
    n.cost_sum = path.cost_sum;
    n.score = path.score;
    ++counters_["rewires"];
  }
}

void Planner::mark_gains_stale() {
  // Near the vehicle, as the paper refreshes them, though the map changes
  // farther out; and not once they are zero (paper §IV-C).
  const Eigen::Vector3d vehicle = tree_.node(tree_.root()).pose.position;
  for (const NodeId id : tree_.index().within(vehicle, config_.update_radius_m,
                                              std::numeric_limits<std::size_t>::max())) {
    TreeNode& n = tree_.node(id);
    if (id == tree_.root() || n.gain <= 0.0 || n.gain_stale) continue;
    n.gain_stale = true;
    stale_.push_back(id);
  }
  std::sort(stale_.begin(), stale_.end(), [&](NodeId a, NodeId b) {
    const double da = (tree_.node(a).pose.position - vehicle).squaredNorm();
    const double db = (tree_.node(b).pose.position - vehicle).squaredNorm();
    return da != db ? da > db : a > b;
  });
}

bool Planner::refresh_one_gain() {
  while (!stale_.empty()) {
    const NodeId id = stale_.back();
    stale_.pop_back();
    // Gone, or computed since (a recheck, a root's zero): nothing to refresh.
    if (!tree_.contains(id) || !tree_.node(id).gain_stale) continue;
    evaluate_again(tree_.node(id));
    ++counters_["gain_refreshes"];
    return true;
  }
  return false;
}

void Planner::evaluate_again(TreeNode& node) {
  const ViewpointGain view = evaluator_.evaluate(node.pose.position, node.pose.yaw);
  node.gain = view.gain;
  node.gain_stale = false;
  values_current_ = false;
  node.gain_update = updates_;
  if (view.yaw == node.pose.yaw) return;
  // Turning to the new yaw changes what the edges to and from it take.
  node.pose.yaw = view.yaw;
  if (node.parent != kNoNode) node.cost = edge_cost(tree_.node(node.parent).pose, node.pose);
  for (const NodeId child : node.children) {
    TreeNode& next = tree_.node(child);
    next.cost = edge_cost(node.pose, next.pose);
  }
}

void Planner::update_values() {
  values_.update(tree_);
  values_current_ = true;
}

double Planner::edge_cost(const Pose4& from, const Pose4& to) const {
  return config_.cost == CostKind::kExecutionTime ? motion_.execution_time(from, to)
                                                  : (to.position - from.position).norm();
}

NodeId Planner::best_scoring_node() const {
  NodeId best = tree_.root();
  // Down the children holding the best value to the node whose own score it is.
  for (;;) {
    const TreeNode& n = tree_.node(best);
    if (best != tree_.root() && n.score >= n.value) return best;
    NodeId next = kNoNode;
    for (const NodeId child : n.children) {
      if (next == kNoNode || tree_.node(child).value > tree_.node(next).value) next = child;
    }
    if (next == kNoNode) return best == tree_.root() ? kNoNode : best;
    best = next;
  }
}

void Planner::recheck_best_path(uint32_t& left) {
  // Gains only fall as the map fills in, so an old gain is an upper bound:
  // the best path is trusted once every gain on it is of the latest map.
  while (left > 0) {
    const NodeId best = best_scoring_node();
    if (best == kNoNode) return;
    bool rechecked = false;
    for (NodeId id = best; id != tree_.root() && left > 0; id = tree_.node(id).parent) {
      TreeNode& n = tree_.node(id);
      if (n.gain_update == updates_) continue;
      evaluate_again(n);
      ++counters_["best_path_rechecks"];
      --left;
      rechecked = true;
    }
    if (!rechecked) return;
    update_values();
  }
}

bool Planner::work_once(WorkShare& share) {
  // A backlog of stale gains (every node near the vehicle after a step)
  // could otherwise eat whole budgets and the tree would stop growing.
  ++share.units;
  const bool full = tree_.size() >= config_.max_tree_nodes;
  if (full || share.refreshes < config_.refresh_share * share.units) {
    if (refresh_one_gain()) {
      ++share.refreshes;
      return false;
    }
  }
  // A new node picks its parent, and rewires its neighbours, by scores: those
  // of the gains just refreshed must be in them.
  if (!values_current_) update_values();
  return expand_once();
}

void Planner::drop_infeasible() {
  // Too many changes back to tell where: every segment.
  const std::optional<Eigen::AlignedBox3d> changed =
      distance_field_.changes().since(changes_checked_);
  changes_checked_ = distance_field_.changes().latest();
  if (changed && changed->isEmpty()) return;
  const std::vector<NodeId> candidates =
      changed ? tree_.index().within(changed->center(),
                                     changed->diagonal().norm() / 2.0 + config_.max_edge_length_m,
                                     std::numeric_limits<std::size_t>::max())
              : tree_.breadth_first();
  for (const NodeId id : candidates) {
    if (id == tree_.root() || !tree_.contains(id)) continue;
    TreeNode& n = tree_.node(id);
    const Eigen::Vector3d& from = tree_.node(n.parent).pose.position;
    if (changed && !changed->intersects(Eigen::AlignedBox3d(from.cwiseMin(n.pose.position),
                                                            from.cwiseMax(n.pose.position)))) {
      continue;
    }
    ++counters_["segments_rechecked"];
    if (!point_is_free(n.pose.position)) {
      remove_infeasible(id);
      continue;
    }
    if (segment_is_free(from, n.pose.position)) continue;
    if (reattach(id)) {
      ++counters_["infeasible_rewired"];
    } else {
      remove_infeasible(id);
    }
  }
}

bool Planner::reattach(NodeId id) {
  const TreeNode& n = tree_.node(id);
  // Neither into its own subtree nor into another detached one.
  const Excluded unreachable = [this, id](NodeId candidate) {
    return tree_.is_ancestor(id, candidate) || !tree_.is_ancestor(tree_.root(), candidate);
  };
  double cost = 0.0;
  const NodeId parent =
      best_parent(n.pose, n.gain, tree_.index().neighbourhood(id), unreachable, &cost);
  return parent != kNoNode && tree_.reparent(id, parent, cost);
}

void Planner::remove_infeasible(NodeId id) {
  if (!config_.rescue_orphans) {
    const std::size_t before = tree_.size();
    tree_.remove_subtree(id);
    counters_["infeasible_removed"] += before - tree_.size();
    return;
  }
  // Descendants that are still feasible hang from the best node in reach;
  // only those with none go too.
  std::vector<NodeId> doomed{id};
  while (!doomed.empty()) {
    const NodeId n = doomed.back();
    doomed.pop_back();
    const std::vector<NodeId> orphans = tree_.release_children(n);
    tree_.remove_subtree(n);
    ++counters_["infeasible_removed"];
    for (const NodeId orphan : orphans) {
      if (point_is_free(tree_.node(orphan).pose.position) && reattach(orphan)) {
        ++counters_["orphans_rescued"];
      } else {
        doomed.push_back(orphan);
      }
    }
  }
}

void Planner::update() {
  if (tree_.empty()) return;
  ++updates_;
  const auto start = Clock::now();
  {
    map::ScopedStageTimer timer(timings_, "gain_marking");
    mark_gains_stale();
  }
  {
    map::ScopedStageTimer timer(timings_, "feasibility_check");
    drop_infeasible();
  }
  {
    map::ScopedStageTimer timer(timings_, "value_pass");
    update_values();
  }
  if (config_.rewiring) {
    map::ScopedStageTimer timer(timings_, "rewiring");
    rewire_all();
    update_values();
  }
  timings_.record("update", std::chrono::duration<double>(Clock::now() - start).count());
}

bool Planner::given_up(const Abandoned& abandoned) {
  if (!map::stop_requested(abandoned)) return false;
  ++counters_["expansion_budgets_abandoned"];
  return true;
}

int Planner::expand(int count, std::chrono::nanoseconds time_limit, BudgetClock clock,
                    const Abandoned& abandoned) {
  if (tree_.empty()) return 0;
  map::ScopedStageTimer timer(timings_, "expansion");
  const BudgetStopwatch spent(clock);
  const bool timed = time_limit != std::chrono::nanoseconds::max();
  measure_tree_extent();
  int added = 0;
  WorkShare share;
  for (int i = 0; i < count; ++i) {
    if (timed && spent.elapsed() > time_limit) {
      ++counters_["expansion_budgets_cut"];
      break;
    }
    if (given_up(abandoned)) break;
    added += work_once(share) ? 1 : 0;
  }
  if (count > 0) update_values();
  return added;
}

int Planner::expand_for(std::chrono::nanoseconds budget, BudgetClock clock,
                        const Abandoned& abandoned) {
  if (tree_.empty()) return 0;
  map::ScopedStageTimer timer(timings_, "expansion");
  const BudgetStopwatch spent(clock);
  measure_tree_extent();
  int added = 0;
  WorkShare share;
  while (spent.elapsed() < budget && (!stale_.empty() || tree_.size() < config_.max_tree_nodes) &&
         !given_up(abandoned)) {
    added += work_once(share) ? 1 : 0;
  }
  update_values();
  return added;
}

Segment Planner::next() {
  Segment segment;
  if (tree_.empty()) return segment;
  update_values();
  uint32_t rechecks_left = config_.best_path_rechecks;
  recheck_best_path(rechecks_left);
  NodeId best = best_branch();
  // Frames since the last update may have closed it (a real-time worker may
  // not have run since): the vehicle is never sent through what the map
  // now holds.
  if (best != kNoNode &&
      !segment_is_free(tree_.node(tree_.root()).pose.position, tree_.node(best).pose.position)) {
    ++counters_["closed_branch_updates"];
    update();
    recheck_best_path(rechecks_left);
    best = best_branch();
  }
  // A value at zero or below is no gain left only where values cannot fall
  // below zero with gain: a linear one can, for gain that does not repay
  // its cost at alpha, and the best of those is still flown.
  if (best == kNoNode || (tree_.node(best).value <= kScoreEpsilon && !holds_gain())) {
    return backtrack();
  }
  const TreeNode& root = tree_.node(tree_.root());
  const TreeNode& chosen = tree_.node(best);
  segment.samples = motion_.sample(root.pose, chosen.pose, config_.trajectory_sample_period_s);
  segment.reason = SegmentReason::kNormal;
  segment.gain = chosen.gain;
  segment.cost = chosen.cost;
  segment.value = chosen.value;
  segment.node = best;
  flown_.push_back(root.pose);
  if (flown_.size() > config_.max_backtrack_poses) flown_.pop_front();
  grown_at_start_ = 0;
  if (config_.persistent_tree) {
    hand_over_root(best);
  } else {
    const Pose4 pose = chosen.pose;
    tree_.reset(pose);
    segment.node = tree_.root();
  }
  ++counters_["root_moves"];
  update_values();
  return segment;
}

NodeId Planner::best_branch() const {
  NodeId best = kNoNode;
  for (const NodeId child : tree_.node(tree_.root()).children) {
    if (best == kNoNode || tree_.node(child).value > tree_.node(best).value) best = child;
  }
  return best;
}

bool Planner::holds_gain() const {
  const auto nodes = tree_.breadth_first();
  return std::any_of(nodes.begin(), nodes.end(), [this](NodeId id) {
    return id != tree_.root() && tree_.node(id).gain > kScoreEpsilon;
  });
}

Segment Planner::look_around() {
  Segment segment;
  const Pose4 here = tree_.node(tree_.root()).pose;
  // A third of a turn: short enough to stay one unambiguous rotation.
  const Pose4 turned{here.position, yaw_difference(0.0, here.yaw + 2.0 * std::numbers::pi / 3.0)};
  segment.samples = motion_.sample(here, turned, config_.trajectory_sample_period_s);
  segment.reason = SegmentReason::kBacktracking;
  segment.cost = edge_cost(here, turned);
  move_root_to(turned);
  segment.node = tree_.root();
  ++counters_["look_arounds"];
  update_values();
  return segment;
}

void Planner::move_root_to(const Pose4& pose) {
  make_room();
  const NodeId id =
      tree_.add(tree_.root(), pose, 0.0, edge_cost(tree_.node(tree_.root()).pose, pose));
  if (config_.persistent_tree) {
    hand_over_root(id);
  } else {
    tree_.reset(pose);
  }
}

void Planner::make_room() {
  if (tree_.size() < config_.max_tree_nodes) return;
  NodeId least = kNoNode;
  for (const NodeId id : tree_.breadth_first()) {
    const TreeNode& node = tree_.node(id);
    if (id == tree_.root() || !node.children.empty()) continue;
    if (least == kNoNode || node.value < tree_.node(least).value) least = id;
  }
  // A tree of the root alone: the bound is below two nodes.
  if (least == kNoNode) return;
  tree_.remove_subtree(least);
  ++counters_["leaves_dropped_for_room"];
}

void Planner::hand_over_root(NodeId id) {
  const NodeId old_root = tree_.root();
  tree_.make_root(id);
  // Zero, whatever a refresh still pending would make of it: the vehicle
  // flies from the pose it was sent to.
  tree_.node(id).gain_stale = false;
  if (old_root == id ||
      segment_is_free(tree_.node(id).pose.position, tree_.node(old_root).pose.position)) {
    return;
  }
  // The way back to the pose left is closed (later frames put a surface
  // within the collision radius of it): the old root could carry its
  // branches no longer, and the next update that looked at it would drop
  // them all with it. They hang from nodes in reach instead, and go only
  // where none is.
  const std::vector<NodeId> branches = tree_.release_children(old_root);
  tree_.remove_subtree(old_root);
  ++counters_["infeasible_removed"];
  // Scored from the new root: the move reversed the path to it. Each branch
  // hung is scored in turn, for it brings nodes in reach of the next.
  update_values();
  for (const NodeId branch : branches) {
    if (reattach(branch)) {
      values_.update_moved(tree_, std::span(&branch, 1), {});
      ++counters_["root_branches_rewired"];
    } else {
      remove_infeasible(branch);
    }
  }
}

Segment Planner::backtrack() {
  Segment segment;
  const Pose4 here = tree_.node(tree_.root()).pose;
  // Back the way the vehicle came, unless the map has closed it since: then
  // to the latest pose it flew from whose way is open, passing over those
  // after it. With every way closed, it looks around and keeps them all:
  // having flown none back, it is not where it started.
  std::size_t open = flown_.size();
  while (open > 0 && !segment_is_free(here.position, flown_[open - 1].position)) --open;
  if (open < flown_.size()) ++counters_["backtracks_closed"];
  if (open == 0 && !flown_.empty()) return look_around();
  flown_.resize(open);
  if (flown_.empty()) {
    // Nodes grown at the start without value: a persistent tree holds them
    // all; a tree discarded at every step, only the last step's, so theirs
    // add up over the look-arounds there (otherwise a baseline with fewer
    // expansions a step than min_nodes_to_finish looked around until the
    // mission's time ran out; counting them over the steps of back-tracking
    // as well ended two of three city runs early, at 98.4 and 97.7 %).
    grown_at_start_ = config_.persistent_tree ? tree_.size() : grown_at_start_ + tree_.size() - 1;
  }
  if (flown_.empty() && grown_at_start_ >= config_.min_nodes_to_finish) {
    segment.reason = SegmentReason::kFinished;
    segment.samples = motion_.sample(here, here, config_.trajectory_sample_period_s);
    segment.node = tree_.root();
    return segment;
  }
  if (flown_.empty()) return look_around();
  const Pose4 back = flown_.back();
  flown_.pop_back();
  // Turn to face the way back, then fly it.
  const Eigen::Vector3d way = back.position - here.position;
  const double facing = way.head<2>().norm() > 1e-6 ? std::atan2(way.y(), way.x()) : here.yaw;
  const Pose4 turned{here.position, facing};
  Pose4 target{back.position, facing};
  // A way that passes over closed poses may be longer than an edge: it is
  // flown an edge at a time, along the open segment, so that no segment
  // outgrows what the session's limits were judged for (one edge after a
  // half turn) and no edge of the tree is longer than its re-checks reach.
  if (way.norm() > config_.max_edge_length_m) {
    flown_.push_back(back);
    target.position = here.position + way.normalized() * config_.max_edge_length_m;
  }
  segment.samples = motion_.sample(here, turned, config_.trajectory_sample_period_s);
  const double offset = segment.samples.back().time_s;
  auto flight = motion_.sample(turned, target, config_.trajectory_sample_period_s);
  for (std::size_t i = 1; i < flight.size(); ++i) {
    flight[i].time_s += offset;
    segment.samples.push_back(flight[i]);
  }
  segment.reason = SegmentReason::kBacktracking;
  segment.cost = edge_cost(here, turned) + edge_cost(turned, target);
  move_root_to(target);
  segment.node = tree_.root();
  ++counters_["backtracks"];
  update_values();
  return segment;
}

}  // namespace ipp::planning
