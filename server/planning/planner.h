#pragma once

#include <Eigen/Core>

#include <chrono>
#include <deque>
#include <functional>
#include <limits>
#include <map>
#include <memory>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include "budget_clock.h"
#include "clearance_rule.h"
#include "gains/gain.h"
#include "map/distance_field.h"
#include "map/stage_timings.h"
#include "map/stop_request.h"
#include "motion_model.h"
#include "planner_config.h"
#include "planning_tree.h"
#include "value_function.h"
#include "viewpoint_evaluator.h"

namespace ipp::planning {

enum class SegmentReason { kNormal, kBacktracking, kFinished };

struct Segment {
  std::vector<TrajectorySample> samples;
  SegmentReason reason = SegmentReason::kFinished;
  double gain = 0.0;
  double cost = 0.0;
  double value = 0.0;
  NodeId node = kNoNode;
};

// Where the planner may go and what it rewards.
struct PlanningSpace {
  Eigen::Vector3d bounds_min;
  Eigen::Vector3d bounds_max;
  ViewConfig view;  // carries the target region
  double horizontal_fov_rad = 1.5707963267948966;
};

// The paper's planner (§III-IV): one RRT*-style tree of viewpoints that is
// expanded, rewired and kept alive from step to step (or, for RH-NBVP,
// discarded after every step). Reads the map it is given; the owner keeps
// the map unchanged while a call runs.
class Planner {
 public:
  Planner(const PlannerConfig& config, const map::TsdfLayer& tsdf,
          const map::DistanceField& distance_field, const PlanningSpace& space, uint64_t seed);

  bool started() const { return !tree_.empty(); }
  // Roots the tree at the vehicle's pose (the first time).
  void start(const Pose4& pose);

  // Takes in what the latest frames changed: marks the gains near the
  // vehicle stale, rewires or drops edges that became infeasible, recomputes
  // the values and runs one rewiring pass over every node.
  void update();
  // Spends `count` units of work: up to `refresh_share` of them refresh
  // stale gains, nearest the vehicle first, the others are expansions (up
  // to `sample_attempts` samples each; once the tree is full, refreshing
  // takes everything). Returns how many nodes were added. Stops early, and
  // counts "expansion_budgets_cut", once `time_limit` has passed on `clock`:
  // a count that a lock-step run keeps to the unit, unless its units take
  // far longer than planned. Either stops early too, and counts
  // "expansion_budgets_abandoned", once `abandoned` (asked between units)
  // says that whoever asked for the budget no longer waits for it.
  using Abandoned = map::StopRequest;
  int expand(int count, std::chrono::nanoseconds time_limit = std::chrono::nanoseconds::max(),
             BudgetClock clock = BudgetClock::kWall, const Abandoned& abandoned = {});
  int expand_for(std::chrono::nanoseconds budget, BudgetClock clock = BudgetClock::kWall,
                 const Abandoned& abandoned = {});
  std::size_t stale_gains() const { return stale_.size(); }

  // Hands out the next segment and moves the root to its end.
  Segment next();

  const PlanningTree& tree() const { return tree_; }
  const std::map<std::string, uint64_t>& counters() const { return counters_; }
  const map::StageTimings& timings() const { return timings_; }

  // Whether the straight segment keeps the collision radius everywhere (or,
  // from a start within it, leaves without approaching: ClearanceRule) and
  // ends clear of it.
  bool segment_is_free(const Eigen::Vector3d& from, const Eigen::Vector3d& to) const;
  // The cost of the edge between two poses: the motion model's time, or the
  // path length, as configured.
  double edge_cost(const Pose4& from, const Pose4& to) const;

 private:
  // A straight extension from a node towards a sample, cut before it comes
  // closer to non-traversable space than the collision radius.
  struct Extension {
    NodeId from;
    Eigen::Vector3d direction;
    double reach;
  };
  // Draws up to `sample_attempts` samples until one gives an extension.
  std::optional<Extension> find_extension();
  std::optional<Extension> extension_towards(const Eigen::Vector3d& sample) const;
  bool expand_once();
  // Refreshes the stale gain nearest the vehicle; false when none is left.
  bool refresh_one_gain();
  void evaluate_again(TreeNode& node);
  // Scores and values of the whole tree, in one pass.
  void update_values();
  // The node whose path score is the tree's best (kNoNode in a bare root).
  NodeId best_scoring_node() const;
  // Computes gains on the best path again, taking each from `left` (a
  // segment's best_path_rechecks), until every gain on it was computed since
  // the latest update().
  void recheck_best_path(uint32_t& left);
  // The root child with the best value (its subtree's best), if any.
  NodeId best_branch() const;
  // Whether any node but the root has gain left.
  bool holds_gain() const;
  // Units of work and refreshes among them, within one budget.
  struct WorkShare {
    int units = 0;
    int refreshes = 0;
  };
  // One unit of planning work; returns whether a node was added.
  bool work_once(WorkShare& share);
  // Whether `abandoned` says so, counted.
  bool given_up(const Abandoned& abandoned);
  Eigen::Vector3d sample_point();
  // Three draws from the planner's generator.
  template <typename Distribution>
  Eigen::Vector3d random_vector(Distribution& distribution);
  // The box around the tree's nodes that bounds global samples when
  // global_sampling_margin_m is set: measured when a budget starts, grown
  // with every node it adds.
  void measure_tree_extent();
  void include_in_extent(const Eigen::Vector3d& position);
  bool point_is_free(const Eigen::Vector3d& point) const;
  ClearanceRule clearance_rule() const;
  bool inside_bounds(const Eigen::Vector3d& point) const;
  // The parent among `candidates` (nodes near `pose`), reachable by a free
  // segment and not `excluded`, that gives a node of `gain` the best score
  // above `must_beat`.
  using Excluded = std::function<bool(NodeId)>;
  NodeId best_parent(const Pose4& pose, double gain, const std::vector<NodeId>& candidates,
                     const Excluded& excluded, double* cost,
                     double must_beat = -std::numeric_limits<double>::infinity()) const;
  void rewire_towards(NodeId node);
  void rewire_all();
  void mark_gains_stale();
  // Checks again the segments whose bounds meet the box around what the map
  // changed since the last check (the distance field's changes), however
  // far from the vehicle: a frame changes it out to its range.
  void drop_infeasible();
  // Hangs a detached or badly linked node from its best parent in reach
  // that the root reaches; false when there is none.
  bool reattach(NodeId node);
  // Removes `node` and its subtree, or with rescue_orphans only the
  // descendants that no node the root reaches can carry.
  void remove_infeasible(NodeId node);
  // Makes `node` the root, its gain, cost and value zero (paper §III-B).
  // The old root stays under it with its other branches while the way back
  // to it is open: the update's rewiring pass moves them where their value
  // rises. Rewiring
  // them at the move and keeping the old root only to carry the rest, seen
  // from again, as the paper words it, left the city's seed 2 circling one
  // corner from 1440 s on (84.1 % explored at 30 minutes, against 100.0 %
  // this way; seeds 1 and 3: 99.9 and 100.0 %).
  void hand_over_root(NodeId node);
  Segment backtrack();
  Segment look_around();
  // Adds `pose` under the root and hands the root over to it; in a full
  // tree, after dropping its leaf of least value (make_room), so that
  // look-arounds and back-tracks keep it to max_tree_nodes too.
  void move_root_to(const Pose4& pose);
  void make_room();

  PlannerConfig config_;
  const map::TsdfLayer& tsdf_;
  const map::DistanceField& distance_field_;
  PlanningSpace space_;
  MotionModel motion_;
  ValueFunction values_;
  std::unique_ptr<Gain> gain_;
  ViewpointEvaluator evaluator_;
  std::mt19937_64 rng_;
  PlanningTree tree_;
  // Poses the vehicle left, for back-tracking: the latest max_backtrack_poses.
  std::deque<Pose4> flown_;
  // Nodes grown without value since the vehicle was last at the start.
  std::size_t grown_at_start_ = 0;
  std::vector<NodeId> stale_;  // farthest first, so the nearest pops first
  uint64_t updates_ = 0;       // of the map, each through update()
  // The distance field's change the segments were last checked against.
  uint64_t changes_checked_ = 0;
  // Every score and value is what update_values() would make of the tree:
  // rewiring may then score only what it moved. A refreshed gain leaves
  // scores behind until the next pass.
  bool values_current_ = false;
  Eigen::Vector3d tree_min_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d tree_max_ = Eigen::Vector3d::Zero();
  std::map<std::string, uint64_t> counters_;
  map::StageTimings timings_;
};

}  // namespace ipp::planning
