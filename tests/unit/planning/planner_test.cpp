#include "planning/planner.h"
#include "planning/value_function.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <memory>
#include <numbers>
#include <random>
#include <set>
#include <string>
#include <tuple>

#include "map/volumetric_map.h"
#include "support/analytic_scene.h"
#include "support/tree_checks.h"

namespace ipp::planning {
namespace {

// A 10 x 10 x 3 m room with a box and a sphere, mapped by the frames the
// vehicle's camera sees while it flies what the planner hands out.
class ClosedLoop {
 public:
  explicit ClosedLoop(PlannerConfig config, uint64_t seed = 1)
      : config_(config),
        map_(map::MapConfig{.octomap_enabled = false},
             {.max_distance_m = config.collision_radius_m + 0.5, .unknown_is_obstacle = true}),
        planner_(config, map_.tsdf(), map_.distance_field(), space(), seed) {
    map_.distance_field().add_clearing_sphere(pose_.position, config.clearing_radius_m);
    sense();
    planner_.start(pose_);
  }

  static PlanningSpace space() {
    PlanningSpace space;
    space.bounds_min = {-5, -5, 0};
    space.bounds_max = {5, 5, 3};
    space.view.target_min = space.bounds_min;
    space.view.target_max = space.bounds_max;
    return space;
  }

  Segment step(int expansions) {
    planner_.update();
    planner_.expand(expansions);
    const Segment segment = planner_.next();
    // A frame every fifth sample (half a second of flight) and at the end.
    for (std::size_t i = 0; i < segment.samples.size(); ++i) {
      pose_ = {segment.samples[i].position, segment.samples[i].yaw};
      if (i % 5 == 4 || i + 1 == segment.samples.size()) sense();
    }
    return segment;
  }

  // A frame from `position` in each of four directions.
  void look_around_from(const Eigen::Vector3d& position) {
    for (int k = 0; k < 4; ++k) {
      const double yaw = k * std::numbers::pi / 2.0;
      map_.integrate(scene_.render(
          testing::test_camera(160, 120),
          testing::look_at(position, position + Eigen::Vector3d(std::cos(yaw), std::sin(yaw), 0))));
    }
  }

  std::size_t observed_voxels() const {
    std::size_t count = 0;
    for (const auto& index : map_.tsdf().block_indices()) {
      const auto* block = map_.tsdf().block(index);
      for (int i = 0; i < map::kBlockVoxels; ++i) count += block->weight(i) > 1e-4f;
    }
    return count;
  }

  const Planner& planner() const { return planner_; }
  Planner& planner() { return planner_; }
  const testing::AnalyticScene& scene() const { return scene_; }

 private:
  void sense() {
    const Eigen::Isometry3d camera = testing::look_at(
        pose_.position,
        pose_.position + Eigen::Vector3d(std::cos(pose_.yaw), std::sin(pose_.yaw), 0));
    map_.integrate(scene_.render(testing::test_camera(), camera));
  }

  PlannerConfig config_;
  testing::AnalyticScene scene_ = testing::room_scene();
  map::VolumetricMap map_;
  Planner planner_;
  Pose4 pose_{{-1.0, -2.5, 1.5}, 0.0};
};

PlannerConfig small_vehicle() {
  PlannerConfig config;
  config.gain = GainKind::kUnknownVolume;
  config.collision_radius_m = 0.4;
  config.clearing_radius_m = 1.0;
  return config;
}

TEST(Planner, ClosedLoopExploresAndNeverFliesThroughObstacles) {
  ClosedLoop loop(small_vehicle());
  std::size_t observed = loop.observed_voxels();
  const std::size_t start = observed;
  int normal_steps = 0;
  for (int step = 0; step < 12; ++step) {
    const Segment segment = loop.step(40);
    ASSERT_FALSE(segment.samples.empty());
    for (const auto& sample : segment.samples) {
      EXPECT_FALSE(loop.scene().inside_solid(sample.position)) << sample.position.transpose();
      EXPECT_GT(loop.scene().surface_distance(sample.position), 0.4 - 0.1)
          << "segment " << step << " passes " << sample.position.transpose();
    }
    normal_steps += segment.reason == SegmentReason::kNormal;
    const std::size_t now = loop.observed_voxels();
    EXPECT_GE(now, observed);
    observed = now;
    testing::expect_valid_tree(loop.planner().tree());
  }
  EXPECT_GT(normal_steps, 8);
  EXPECT_GT(observed, start * 2) << "the map grew step after step";
  EXPECT_GT(loop.planner().counters().at("expansions"), 60u);
  EXPECT_GT(loop.planner().counters().at("gain_refreshes"), 0u);
  EXPECT_GT(loop.planner().counters().at("rewires"), 0u);
}

// Extensions of the greatest length included: a parent the node it grew
// from could not see would never be offered to it again, when rewiring.
TEST(Planner, EveryParentLiesWithinTheReachItsChildChoseParentsIn) {
  const PlannerConfig config = small_vehicle();
  ClosedLoop loop(config);
  std::size_t full_length = 0;
  for (int step = 0; step < 6; ++step) {
    loop.step(40);
    const PlanningTree& tree = loop.planner().tree();
    for (const NodeId id : tree.breadth_first()) {
      const TreeNode& node = tree.node(id);
      if (node.parent == kNoNode) continue;
      const Eigen::Vector3d& parent = tree.node(node.parent).pose.position;
      const double length = (node.pose.position - parent).norm();
      full_length += length > config.max_edge_length_m - 1e-6;
      const auto reach = tree.index().within(node.pose.position, config.max_edge_length_m, 1000);
      EXPECT_NE(std::find(reach.begin(), reach.end(), node.parent), reach.end())
          << "node " << id << " at " << length << " m from its parent";
    }
  }
  EXPECT_GT(full_length, 0u) << "no extension of the greatest length to check";
}

// A linear value below zero is a branch whose gain does not repay its cost
// at alpha, not a tree without gain: the best is flown as the paper's
// planner flies it, rather than backing off and finishing with gain left.
TEST(Planner, LinearValuesBelowZeroStillLeadWhileGainIsLeft) {
  PlannerConfig config = small_vehicle();
  config.value = ValueKind::kLinear;
  config.linear_alpha = 1e6;
  ClosedLoop loop(config);
  for (int step = 0; step < 4; ++step) {
    const Segment segment = loop.step(40);
    EXPECT_EQ(segment.reason, SegmentReason::kNormal) << "step " << step;
    EXPECT_LT(segment.value, 0.0);
  }
}

TEST(Planner, ValuesStayTheGlobalNormalisationOfTheTree) {
  ClosedLoop loop(small_vehicle());
  for (int step = 0; step < 4; ++step) {
    loop.step(30);
    const auto& tree = loop.planner().tree();
    for (const NodeId id : tree.breadth_first()) {
      EXPECT_NEAR(tree.node(id).value, testing::brute_force_gn(tree, id), 1e-9);
    }
  }
}

TEST(Planner, EdgeCostsStayThoseOfTheirPosesThroughRefreshesAndRootMoves) {
  for (const CostKind cost : {CostKind::kExecutionTime, CostKind::kPathLength}) {
    PlannerConfig config = small_vehicle();
    config.cost = cost;
    ClosedLoop loop(config);
    for (int step = 0; step < 6; ++step) {
      loop.step(30);
      // Refreshed gains turn their nodes to new yaws.
      loop.planner().update();
      loop.planner().expand(30);
      const auto& tree = loop.planner().tree();
      for (const NodeId id : tree.breadth_first()) {
        if (id == tree.root()) continue;
        const TreeNode& n = tree.node(id);
        EXPECT_NEAR(n.cost, loop.planner().edge_cost(tree.node(n.parent).pose, n.pose), 1e-9)
            << "node " << id << " at step " << step;
      }
    }
    EXPECT_GT(loop.planner().counters().at("gain_refreshes"), 0u);
  }
}

uint64_t count_of(const Planner& planner, const std::string& counter) {
  const auto it = planner.counters().find(counter);
  return it == planner.counters().end() ? 0 : it->second;
}

// Two-stage sampling: near the vehicle while fewer than local_sampling_count
// nodes lie within local_sampling_radius_m of it, then over the bounds.
TEST(Planner, SamplesNearTheVehicleUntilEnoughNodesAreThereThenAllOver) {
  PlannerConfig config = small_vehicle();
  ClosedLoop local(config);
  Planner& planner = local.planner();
  const Eigen::Vector3d vehicle = planner.tree().node(planner.tree().root()).pose.position;
  const auto near_vehicle = [&](const Planner& p) {
    return p.tree().index().count_within(vehicle, config.local_sampling_radius_m);
  };
  planner.expand(8);
  EXPECT_EQ(count_of(planner, "global_samples"), 0u) << "too few nodes near the vehicle yet";
  EXPECT_GT(count_of(planner, "local_samples"), 0u);
  const std::size_t near_after_8 = near_vehicle(planner);
  planner.expand(200);
  EXPECT_GE(near_vehicle(planner), config.local_sampling_count);
  EXPECT_GT(count_of(planner, "global_samples"), 0u);
  const uint64_t local_samples = count_of(planner, "local_samples");
  planner.expand(50);
  EXPECT_EQ(count_of(planner, "local_samples"), local_samples) << "enough nodes are near it";

  config.local_sampling = false;
  ClosedLoop global(config);
  global.planner().expand(8);
  EXPECT_EQ(count_of(global.planner(), "local_samples"), 0u);
  EXPECT_GT(near_after_8, near_vehicle(global.planner()))
      << "sampling near the vehicle puts nodes near it sooner";
}

// RRT*'s choice of parent: of the nodes within reach (the nearest
// max_parent_candidates), the one through which the new node scores best.
TEST(Planner, ANewNodeHangsFromTheCandidateItScoresBestThrough) {
  const PlannerConfig config = small_vehicle();
  ClosedLoop loop(config);
  for (int step = 0; step < 3; ++step) loop.step(30);
  Planner& planner = loop.planner();
  planner.update();
  planner.expand(static_cast<int>(planner.stale_gains()));  // the refreshes first
  const PlanningTree& tree = planner.tree();
  const ValueFunction values(config);
  int checked = 0;
  int not_nearest = 0;
  for (int k = 0; k < 60; ++k) {
    const std::vector<NodeId> before = tree.breadth_first();
    const std::set<NodeId> old(before.begin(), before.end());
    if (planner.expand(1) == 0) continue;
    NodeId added = kNoNode;
    for (const NodeId id : tree.breadth_first()) {
      if (!old.contains(id)) added = id;
    }
    ASSERT_NE(added, kNoNode);
    const TreeNode& n = tree.node(added);
    // The candidates it was offered: itself aside, the nearest within reach.
    std::vector<NodeId> candidates = tree.index().within(n.pose.position, config.max_edge_length_m,
                                                         config.max_parent_candidates + 1);
    candidates.erase(std::find(candidates.begin(), candidates.end(), added));
    candidates.resize(std::min<std::size_t>(candidates.size(), config.max_parent_candidates));
    ASSERT_NE(std::find(candidates.begin(), candidates.end(), n.parent), candidates.end());
    not_nearest += n.parent != candidates.front();
    for (const NodeId candidate : candidates) {
      // Neighbours rewired to it since, with what hangs from them, were
      // no candidates then.
      if (tree.is_ancestor(added, candidate)) continue;
      const TreeNode& c = tree.node(candidate);
      if (!planner.segment_is_free(c.pose.position, n.pose.position)) continue;
      EXPECT_LE(values.extend(c, n.gain, planner.edge_cost(c.pose, n.pose)).score, n.score + 1e-9)
          << "node " << added << " would score more through " << candidate << " than through "
          << n.parent;
    }
    ++checked;
  }
  EXPECT_GT(checked, 40);
  EXPECT_GT(not_nearest, 0) << "some chose another than the nearest";
}

TEST(Planner, ARootMoveKeepsEveryNodeWithTheOldRootUnderTheNewOne) {
  ClosedLoop loop(small_vehicle());
  int root_moves = 0;
  for (int step = 0; step < 6; ++step) {
    loop.step(30);
    Planner& planner = loop.planner();
    const PlanningTree& tree = planner.tree();
    const NodeId old_root = tree.root();
    const std::vector<NodeId> before = tree.breadth_first();
    std::vector<NodeId> branches = tree.node(old_root).children;
    const Segment segment = planner.next();
    if (segment.reason != SegmentReason::kNormal) continue;
    ++root_moves;
    for (const NodeId id : before) EXPECT_TRUE(tree.contains(id)) << "node " << id << " lost";
    EXPECT_EQ(tree.size(), before.size());
    EXPECT_EQ(tree.root(), segment.node);
    EXPECT_EQ(tree.node(old_root).parent, tree.root());
    // The old root carries its other branches.
    branches.erase(std::find(branches.begin(), branches.end(), segment.node));
    for (const NodeId branch : branches) EXPECT_EQ(tree.node(branch).parent, old_root);
    testing::expect_valid_tree(tree);
    for (const NodeId id : tree.breadth_first()) {
      EXPECT_NEAR(tree.node(id).value, testing::brute_force_gn(tree, id), 1e-9);
    }
  }
  EXPECT_GE(root_moves, 4) << "the steps checked";
}

TEST(Planner, TheRootKeepsThePoseItWasSentToThroughRefreshes) {
  ClosedLoop loop(small_vehicle());
  for (int step = 0; step < 3; ++step) loop.step(30);
  Planner& planner = loop.planner();
  // The gains near the vehicle go stale, the next root's among them, and
  // the root moves before any is refreshed.
  planner.update();
  ASSERT_GT(planner.stale_gains(), 0u);
  const Segment segment = planner.next();
  ASSERT_EQ(segment.reason, SegmentReason::kNormal);
  const uint64_t refreshes = count_of(planner, "gain_refreshes");
  planner.expand(static_cast<int>(planner.stale_gains()) + 10);
  EXPECT_GT(count_of(planner, "gain_refreshes"), refreshes);
  const TreeNode& root = planner.tree().node(planner.tree().root());
  EXPECT_EQ(root.gain, 0.0);
  EXPECT_EQ(root.pose.position, segment.samples.back().position);
  EXPECT_NEAR(yaw_difference(root.pose.yaw, segment.samples.back().yaw), 0.0, 1e-9);
}

TEST(Planner, ExpansionsAfterGainRefreshesChooseByTheRefreshedScores) {
  // A budget that refreshes the stale gains and then expands grows the tree
  // a budget of the refreshes alone and then one of the expansions grows:
  // the second budget starts with every score current.
  for (uint64_t seed = 1; seed <= 4; ++seed) {
    std::array<std::vector<std::tuple<NodeId, NodeId, double>>, 2> grown;
    for (const bool split : {false, true}) {
      ClosedLoop loop(small_vehicle(), seed);
      for (int step = 0; step < 3; ++step) loop.step(40);
      Planner& planner = loop.planner();
      planner.update();
      const int stale = static_cast<int>(planner.stale_gains());
      ASSERT_GT(stale, 0);
      constexpr int kExpansions = 40;
      if (split) {
        planner.expand(stale);
        planner.expand(kExpansions);
      } else {
        planner.expand(stale + kExpansions);
      }
      for (const NodeId id : planner.tree().breadth_first()) {
        const TreeNode& n = planner.tree().node(id);
        grown[split].emplace_back(id, n.parent, n.value);
      }
    }
    EXPECT_EQ(grown[0], grown[1]) << "seed " << seed;
  }
}

TEST(Planner, AnUpdateRemovesOnlyNodesThatBecameInfeasibleAndWhatHungFromThem) {
  // Where the map only grows round the tree (what an obstacle that strikes it
  // takes: AnObstacleTakesOnlyTheNodesWithNowhereElseToGo).
  ClosedLoop loop(small_vehicle());
  for (int step = 0; step < 6; ++step) {
    // The frames of the segment flown changed the map.
    loop.step(30);
    Planner& planner = loop.planner();
    const PlanningTree& tree = planner.tree();
    std::map<NodeId, std::pair<NodeId, Eigen::Vector3d>> before;
    for (const NodeId id : tree.breadth_first()) {
      before[id] = {tree.node(id).parent, tree.node(id).pose.position};
    }
    planner.update();
    // Nodes are only removed here, so ids present are the same nodes.
    std::set<NodeId> removed;
    for (const NodeId id : tree.breadth_first()) ASSERT_TRUE(before.contains(id));
    for (const auto& [id, link] : before) {
      if (!tree.contains(id)) removed.insert(id);
    }
    for (const NodeId id : removed) {
      const auto& [parent, position] = before.at(id);
      const bool infeasible = !planner.segment_is_free(before.at(parent).second, position);
      EXPECT_TRUE(infeasible || removed.contains(parent))
          << "node " << id << " was feasible and so was its parent";
    }
    // And what stays hangs by edges the map leaves free.
    for (const NodeId id : tree.breadth_first()) {
      if (id == tree.root()) continue;
      EXPECT_TRUE(planner.segment_is_free(tree.node(tree.node(id).parent).pose.position,
                                          tree.node(id).pose.position))
          << "node " << id;
    }
    testing::expect_valid_tree(tree);
  }
}
TEST(Planner, SameSeedSameRun) {
  // Every node of the tree after every step: ids, links, poses and gains.
  using Step = std::vector<std::tuple<NodeId, NodeId, Eigen::Vector3d, double, double>>;
  std::vector<Step> first;
  std::vector<Step> second;
  for (auto* run : {&first, &second}) {
    ClosedLoop loop(small_vehicle(), 42);
    for (int step = 0; step < 5; ++step) {
      loop.step(25);
      const PlanningTree& tree = loop.planner().tree();
      Step nodes;
      for (const NodeId id : tree.breadth_first()) {
        const TreeNode& n = tree.node(id);
        nodes.emplace_back(id, n.parent, n.pose.position, n.pose.yaw, n.gain);
      }
      run->push_back(std::move(nodes));
    }
  }
  ASSERT_EQ(first.size(), second.size());
  for (std::size_t i = 0; i < first.size(); ++i) {
    EXPECT_GT(first[i].size(), 1u);
    EXPECT_TRUE(first[i] == second[i]) << "step " << i;
  }
}

TEST(Planner, BaselineDiscardsTheTreeEveryStep) {
  PlannerConfig config = small_vehicle();
  config.persistent_tree = false;
  config.local_sampling = false;
  config.rewiring = false;
  config.value = ValueKind::kExponential;
  ClosedLoop loop(config);
  for (int step = 0; step < 3; ++step) {
    loop.step(30);
    EXPECT_EQ(loop.planner().tree().size(), 1u) << "only the new root survives a step";
  }
  EXPECT_EQ(loop.planner().counters().count("rewires"), 0u);
}

// A planner whose target lies far out of sight: nothing in reach has value.
std::unique_ptr<Planner> planner_without_gain(const PlannerConfig& config,
                                              map::VolumetricMap& map) {
  PlanningSpace space = ClosedLoop::space();
  space.view.target_min = {100, 100, 100};
  space.view.target_max = {101, 101, 101};
  map.distance_field().add_clearing_sphere({0, 0, 1.5}, 1.5);
  auto planner = std::make_unique<Planner>(config, map.tsdf(), map.distance_field(), space, 3);
  planner->start({{0, 0, 1.5}, 0.0});
  planner->expand(20);
  return planner;
}

TEST(Planner, NothingLeftToGainFinishes) {
  PlannerConfig config = small_vehicle();
  config.min_nodes_to_finish = 1;
  map::VolumetricMap map(map::MapConfig{}, {.max_distance_m = 1.0, .unknown_is_obstacle = true});
  const auto planner = planner_without_gain(config, map);
  const Segment segment = planner->next();
  EXPECT_EQ(segment.reason, SegmentReason::kFinished);
  EXPECT_EQ(segment.samples.size(), 1u);
}

TEST(Planner, AYoungTreeWithoutGainLooksAroundInsteadOfFinishing) {
  PlannerConfig config = small_vehicle();
  config.min_nodes_to_finish = 1000;
  map::VolumetricMap map(map::MapConfig{}, {.max_distance_m = 1.0, .unknown_is_obstacle = true});
  const auto planner = planner_without_gain(config, map);
  const Segment segment = planner->next();
  EXPECT_EQ(segment.reason, SegmentReason::kBacktracking);
  ASSERT_GT(segment.samples.size(), 1u);
  EXPECT_LT((segment.samples.back().position - segment.samples.front().position).norm(), 1e-9);
  EXPECT_NEAR(std::abs(yaw_difference(segment.samples.front().yaw, segment.samples.back().yaw)),
              2.0 * std::numbers::pi / 3.0, 1e-6);
  EXPECT_EQ(planner->counters().at("look_arounds"), 1u);
}

// Each look-around adds the pose it turns to; a vehicle that finds nothing
// to gain for long would otherwise grow a full tree without bound.
TEST(Planner, LookAroundsKeepAFullTreeToItsNodeLimit) {
  PlannerConfig config = small_vehicle();
  config.min_nodes_to_finish = 1000;
  config.max_tree_nodes = 12;
  map::VolumetricMap map(map::MapConfig{}, {.max_distance_m = 1.0, .unknown_is_obstacle = true});
  const auto planner = planner_without_gain(config, map);
  ASSERT_EQ(planner->tree().size(), 12u);
  for (int turn = 0; turn < 6; ++turn) {
    EXPECT_EQ(planner->next().reason, SegmentReason::kBacktracking);
    EXPECT_LE(planner->tree().size(), 12u) << "turn " << turn;
    testing::expect_valid_tree(planner->tree());
  }
  EXPECT_EQ(planner->counters().at("leaves_dropped_for_room"), 6u);
}

TEST(Planner, ABaselineFinishesOnceItsTreesAtTheStartHaveGrownEnoughWithoutValue) {
  // Fewer expansions a step than min_nodes_to_finish: no one tree, discarded
  // at each look-around, grows big enough to finish with.
  PlannerConfig config = small_vehicle();
  config.persistent_tree = false;
  config.local_sampling = false;
  config.rewiring = false;
  config.min_nodes_to_finish = 60;
  map::VolumetricMap map(map::MapConfig{}, {.max_distance_m = 1.0, .unknown_is_obstacle = true});
  const auto planner = planner_without_gain(config, map);
  std::vector<SegmentReason> reasons;
  std::size_t grown = 0;
  for (int step = 0; step < 10 && (reasons.empty() || reasons.back() != SegmentReason::kFinished);
       ++step) {
    if (step > 0) planner->expand(20);
    ASSERT_GT(planner->tree().size(), 1u);
    ASSERT_LE(planner->tree().size(), 21u) << "a tree of one step's expansions";
    grown += planner->tree().size() - 1;
    reasons.push_back(planner->next().reason);
    if (reasons.back() != SegmentReason::kFinished) {
      EXPECT_EQ(reasons.back(), SegmentReason::kBacktracking);
      EXPECT_LT(grown, 60u);
    }
  }
  ASSERT_EQ(reasons.back(), SegmentReason::kFinished);
  EXPECT_GE(grown, 60u);
  EXPECT_EQ(planner->counters().at("look_arounds"), reasons.size() - 1);
}

TEST(Planner, ALookAroundCostsWhatTheConfiguredCostCounts) {
  for (const CostKind cost : {CostKind::kExecutionTime, CostKind::kPathLength}) {
    PlannerConfig config = small_vehicle();
    config.min_nodes_to_finish = 1000;
    config.cost = cost;
    map::VolumetricMap map(map::MapConfig{}, {.max_distance_m = 1.0, .unknown_is_obstacle = true});
    const auto planner = planner_without_gain(config, map);
    const Segment segment = planner->next();
    ASSERT_EQ(planner->counters().at("look_arounds"), 1u);
    // A third of a turn at pi/2 rad/s, or no path at all.
    EXPECT_NEAR(segment.cost, cost == CostKind::kExecutionTime ? 4.0 / 3.0 : 0.0, 1e-6);
    const auto& tree = planner->tree();
    for (const NodeId id : tree.breadth_first()) {
      if (id == tree.root()) continue;
      EXPECT_NEAR(tree.node(id).cost,
                  planner->edge_cost(tree.node(tree.node(id).parent).pose, tree.node(id).pose),
                  1e-9);
    }
  }
}

TEST(Planner, AVehicleFoundWithinTheCollisionRadiusBacksAwayFromTheSurface) {
  // Later frames put a wall closer to the vehicle than the radius (pose
  // drift, a surface first seen whole): it may leave, but not approach.
  const PlannerConfig config = small_vehicle();
  map::VolumetricMap map(map::MapConfig{.octomap_enabled = false},
                         {.max_distance_m = 1.0, .unknown_is_obstacle = true});
  testing::AnalyticScene scene;
  scene.add(testing::make_box({0.3, -3, 0}, {0.8, 3, 3}));
  const Eigen::Vector3d start(0.0, 0.0, 1.5);
  map.distance_field().add_clearing_sphere(start, 2.0);
  map.integrate(scene.render(testing::test_camera(), testing::look_at(start, {1, 0, 1.5})));
  const double start_distance = map.distance_field().distance(start);
  ASSERT_GT(start_distance, 0.0);
  ASSERT_LT(start_distance, config.collision_radius_m);

  Planner planner(config, map.tsdf(), map.distance_field(), ClosedLoop::space(), 4);
  planner.start({start, 0.0});
  EXPECT_GT(planner.expand(30), 0);
  const std::size_t grown = planner.tree().size();
  const Segment segment = planner.next();
  ASSERT_EQ(segment.reason, SegmentReason::kNormal);
  // No way leads back to the start: it stays in the tree no longer (the
  // next update to look at it would drop every branch it carried with it),
  // and only it went.
  for (const NodeId id : planner.tree().breadth_first()) {
    EXPECT_GT((planner.tree().node(id).pose.position - start).norm(), 1e-6) << "node " << id;
  }
  EXPECT_EQ(planner.tree().size() + planner.counters().at("infeasible_removed"), grown);
  EXPECT_EQ(planner.counters().at("infeasible_removed"), 1u);
  const double tolerance = map.distance_field().grid().voxel_size() / 2.0;
  double farthest = start_distance;
  for (const auto& sample : segment.samples) {
    const double distance = map.distance_field().distance(sample.position);
    EXPECT_GE(distance, std::min(farthest, config.collision_radius_m) - tolerance)
        << sample.position.transpose();
    farthest = std::max(farthest, distance);
  }
  EXPECT_GE(map.distance_field().distance(segment.samples.back().position),
            config.collision_radius_m);
}

TEST(Planner, ABudgetOfExpansionsStopsAtItsTimeLimit) {
  map::VolumetricMap map(map::MapConfig{.octomap_enabled = false},
                         {.max_distance_m = 1.0, .unknown_is_obstacle = true});
  map.distance_field().add_clearing_sphere({0, 0, 1.5}, 3.0);
  Planner planner(small_vehicle(), map.tsdf(), map.distance_field(), ClosedLoop::space(), 6);
  planner.start({{0, 0, 1.5}, 0.0});
  EXPECT_EQ(planner.expand(1000, std::chrono::nanoseconds(0)), 0);
  EXPECT_EQ(planner.counters().at("expansion_budgets_cut"), 1u);
  EXPECT_GT(planner.expand(30, std::chrono::hours(1)), 0);
  EXPECT_EQ(planner.counters().at("expansion_budgets_cut"), 1u);
  // Cut part-way, on the thread's CPU clock: no machine grows ten million
  // nodes in 20 ms, and some are grown before the limit.
  const int added =
      planner.expand(10'000'000, std::chrono::milliseconds(20), BudgetClock::kThreadCpu);
  EXPECT_GT(added, 0);
  EXPECT_LT(added, 10'000'000);
  EXPECT_EQ(planner.counters().at("expansion_budgets_cut"), 2u);
}

// Nodes added and samples rejected by 30 expansions in bounds far larger
// than the traversable space around the start, where global samples often
// fail.
std::pair<int, uint64_t> grow_in_open_bounds(uint32_t attempts, double sampling_margin_m) {
  PlannerConfig config = small_vehicle();
  config.local_sampling = false;
  config.sample_attempts = attempts;
  config.global_sampling_margin_m = sampling_margin_m;
  map::VolumetricMap map(map::MapConfig{}, {.max_distance_m = 1.0, .unknown_is_obstacle = true});
  map.distance_field().add_clearing_sphere({0, 0, 5}, 8.0);
  PlanningSpace space = ClosedLoop::space();
  space.bounds_min = {-50, -50, 0};
  space.bounds_max = {50, 50, 10};
  Planner planner(config, map.tsdf(), map.distance_field(), space, 5);
  planner.start({{0, 0, 5}, 0.0});
  const int added = planner.expand(30);
  EXPECT_EQ(planner.counters().at("expansions"), static_cast<uint64_t>(added));
  return {added, planner.counters().at("expansions_rejected")};
}

// The budget counts gain evaluations, so an expansion keeps drawing samples
// until one leads somewhere.
TEST(Planner, AnExpansionDrawsSamplesUntilOneLeadsIntoTraversableSpace) {
  const auto [persistent, persistent_rejected] = grow_in_open_bounds(200, 0.0);
  const auto [single, single_rejected] = grow_in_open_bounds(1, 0.0);
  EXPECT_EQ(persistent, 30) << "every unit of the budget became a node";
  EXPECT_GT(persistent_rejected, 0u);
  EXPECT_LT(single, persistent);
  EXPECT_EQ(single + single_rejected, 30u) << "one sample per unit: a node or a rejection";
}

TEST(Planner, GlobalSamplesNearTheTreeFailFarLessOften) {
  const auto [everywhere, everywhere_rejected] = grow_in_open_bounds(200, 0.0);
  const auto [near, near_rejected] = grow_in_open_bounds(200, 3.0);
  EXPECT_EQ(near, everywhere);
  EXPECT_LT(near_rejected * 2, everywhere_rejected);
}

// The paper's order: the gains nearest the vehicle, which its next view
// changed the most, first.
TEST(Planner, StaleGainsAreRefreshedNearestTheVehicleFirst) {
  PlannerConfig config = small_vehicle();
  config.sample_attempts = 100;  // a tree large enough for a backlog
  ClosedLoop loop(config);
  loop.step(120);
  Planner& planner = loop.planner();
  planner.update();
  const PlanningTree& tree = planner.tree();
  const Eigen::Vector3d vehicle = tree.node(tree.root()).pose.position;
  std::vector<std::pair<double, NodeId>> stale;
  for (const NodeId id : tree.breadth_first()) {
    if (tree.node(id).gain_stale) {
      stale.emplace_back((tree.node(id).pose.position - vehicle).squaredNorm(), id);
    }
  }
  ASSERT_EQ(stale.size(), planner.stale_gains());
  ASSERT_GE(stale.size(), 20u);
  std::sort(stale.begin(), stale.end());
  constexpr std::size_t kRefreshes = 10;
  planner.expand(kRefreshes);
  for (std::size_t i = 0; i < stale.size(); ++i) {
    EXPECT_EQ(tree.node(stale[i].second).gain_stale, i >= kRefreshes)
        << "the " << i << "th nearest stale gain, " << std::sqrt(stale[i].first) << " m away";
  }
}

TEST(Planner, RefreshingStaleGainsTakesAtMostItsShareOfABudget) {
  for (const double share : {0.25, 1.0}) {
    PlannerConfig config = small_vehicle();
    config.refresh_share = share;
    config.sample_attempts = 100;  // a tree large enough for a backlog
    ClosedLoop loop(config);
    loop.step(120);
    Planner& planner = loop.planner();
    planner.update();
    const std::size_t stale = planner.stale_gains();
    ASSERT_GE(stale, 20u) << "a backlog: the nodes near the vehicle";
    const auto count = [&](const char* name) {
      const auto it = planner.counters().find(name);
      return it == planner.counters().end() ? uint64_t{0} : it->second;
    };
    const uint64_t refreshed = count("gain_refreshes");
    const int added = planner.expand(20);
    const uint64_t refreshes = count("gain_refreshes") - refreshed;
    EXPECT_EQ(refreshes, static_cast<uint64_t>(std::ceil(share * 20))) << "share " << share;
    EXPECT_EQ(static_cast<uint64_t>(added), 20 - refreshes) << "the rest grew the tree";
    EXPECT_EQ(planner.stale_gains(), stale - refreshes);
  }
}

// A full tree whose best branch is then seen from some of its nodes: gains away
// from the vehicle are not refreshed, so the branch's stay stale. Returns
// the segment next() hands out with `rechecks` (and, when `refresh_all`,
// after every gain in the tree was computed again).
Segment segment_after_a_stale_branch(uint32_t rechecks, bool refresh_all,
                                     uint64_t* rechecked = nullptr) {
  PlannerConfig config = small_vehicle();
  config.max_tree_nodes = 60;
  config.update_radius_m = refresh_all ? 100.0 : 0.0;
  config.best_path_rechecks = rechecks;
  ClosedLoop loop(config);
  Planner& planner = loop.planner();
  planner.expand(200);
  const PlanningTree& tree = planner.tree();
  EXPECT_EQ(tree.size(), 60u);
  const NodeId root = tree.root();
  NodeId branch = kNoNode;
  for (const NodeId child : tree.node(root).children) {
    if (branch == kNoNode || tree.node(child).value > tree.node(branch).value) branch = child;
  }
  for (const NodeId id : tree.breadth_first()) {
    NodeId above = id;
    while (above != root && above != branch) above = tree.node(above).parent;
    if (above == branch && id % 6 == 0) loop.look_around_from(tree.node(id).pose.position);
  }
  planner.update();
  planner.expand(refresh_all ? 1000 : 0);  // a full tree: refreshes only
  const Segment segment = planner.next();
  if (rechecked) {
    const auto it = planner.counters().find("best_path_rechecks");
    *rechecked = it == planner.counters().end() ? 0 : it->second;
  }
  return segment;
}

TEST(Planner, RecheckingTheBestPathChoosesByTheGainsOfTheLatestMap) {
  const Segment fresh = segment_after_a_stale_branch(0, true);
  const Segment stale = segment_after_a_stale_branch(0, false);
  EXPECT_GT(stale.value, 10.0 * fresh.value) << "old gains promise what is seen already";
  uint64_t rechecked = 0;
  const Segment rechecking = segment_after_a_stale_branch(1000, false, &rechecked);
  EXPECT_EQ(rechecking.node, fresh.node);
  EXPECT_NEAR(rechecking.value, fresh.value, 1e-9 * fresh.value);
  EXPECT_GT(rechecked, 0u);
  segment_after_a_stale_branch(5, false, &rechecked);
  EXPECT_EQ(rechecked, 5u) << "at most best_path_rechecks gains per segment";
}

// A tree grown in cleared space, into which an obstacle can appear.
class ClearedSpaceTree {
 public:
  inline static const Eigen::Vector3d kStart{0, 0, 3};

  explicit ClearedSpaceTree(const PlannerConfig& config, double field_voxel_m = 0.1)
      : map_(map::MapConfig{},
             {.max_distance_m = 1.0, .unknown_is_obstacle = true, .voxel_size_m = field_voxel_m}),
        planner_(config, map_.tsdf(), map_.distance_field(), space(), 9) {
    map_.distance_field().add_clearing_sphere(kStart, 6.0);
    planner_.start({kStart, 0.0});
    planner_.expand(300);
  }

  // A sphere among the nodes, seen from one side; then the update step.
  void strike() { strike_at({1.5, 0.0, 3.0}, 0.6, true); }
  // A sphere seen from the tree's start, then the update step or not.
  void strike_at(const Eigen::Vector3d& centre, double radius, bool update) {
    testing::AnalyticScene scene;
    scene.add(testing::make_sphere(centre, radius));
    const Eigen::Vector3d from = centre + 2.5 * (kStart - centre).normalized();
    map_.integrate(scene.render(testing::test_camera(320, 240), testing::look_at(from, centre)));
    if (update) planner_.update();
  }

  double clearance(const Eigen::Vector3d& position) const {
    return map_.distance_field().distance(position);
  }
  Planner& planner() { return planner_; }

 private:
  static PlanningSpace space() {
    PlanningSpace space = ClosedLoop::space();
    space.bounds_min = {-4, -4, 0.5};
    space.bounds_max = {4, 4, 5.5};
    return space;
  }

  map::VolumetricMap map_;
  Planner planner_;
};

// Extensions step along the edge by collision_check_step_m, and end at the
// edge's length whether or not it is a whole number of steps.
TEST(Planner, EdgesReachTheirFullLengthWhateverTheCheckStep) {
  for (const double step : {0.4, 2.0}) {
    PlannerConfig config = small_vehicle();
    config.local_sampling = false;
    config.collision_check_step_m = step;
    ClearedSpaceTree grown(config);
    const PlanningTree& tree = grown.planner().tree();
    ASSERT_GT(tree.size(), 100u) << "step " << step;
    double longest = 0.0;
    for (const NodeId id : tree.breadth_first()) {
      if (id == tree.root()) continue;
      const TreeNode& n = tree.node(id);
      longest = std::max(longest, (n.pose.position - tree.node(n.parent).pose.position).norm());
    }
    EXPECT_NEAR(longest, config.max_edge_length_m, 1e-6) << "step " << step;
  }
}

// Without rewiring a node hangs from the node it grew from by the edge the
// extension stepped along, which must pass the check every edge is held to.
TEST(Planner, EveryEdgeGrownPassesTheSegmentCheck) {
  PlannerConfig config = small_vehicle();
  config.rewiring = false;
  // A radius at which, in this room, the extensions' steps passed between
  // corners the segment check finds (4 edges of seeds 1-3, before).
  config.collision_radius_m = 0.25;
  std::size_t edges = 0;
  for (const uint64_t seed : {1, 2, 3}) {
    ClosedLoop loop(config, seed);
    for (int step = 0; step < 4; ++step) {
      loop.step(60);
      Planner& planner = loop.planner();
      planner.update();
      planner.expand(100);
      const PlanningTree& tree = planner.tree();
      for (const NodeId id : tree.breadth_first()) {
        if (id == tree.root()) continue;
        const TreeNode& n = tree.node(id);
        ++edges;
        EXPECT_TRUE(planner.segment_is_free(tree.node(n.parent).pose.position, n.pose.position))
            << "seed " << seed << " step " << step << ": node " << id;
      }
    }
  }
  EXPECT_GT(edges, 1000u);
}

TEST(Planner, ABranchClosedSinceTheLastUpdateIsNeverHandedOut) {
  PlannerConfig config = small_vehicle();
  config.local_sampling = false;
  ClearedSpaceTree grown(config);
  Planner& planner = grown.planner();
  planner.update();
  const PlanningTree& tree = planner.tree();
  NodeId best = kNoNode;
  for (const NodeId child : tree.node(tree.root()).children) {
    if (best == kNoNode || tree.node(child).value > tree.node(best).value) best = child;
  }
  ASSERT_NE(best, kNoNode);
  // An obstacle just past the end of the branch next() would choose, seen
  // without an update.
  const Eigen::Vector3d root = tree.node(tree.root()).pose.position;
  const Eigen::Vector3d end = tree.node(best).pose.position;
  grown.strike_at(end + 0.2 * (end - root).normalized(), 0.15, /*update=*/false);
  ASSERT_GT(grown.clearance(root), config.collision_radius_m);
  ASSERT_FALSE(planner.segment_is_free(root, end));

  const Segment segment = planner.next();
  EXPECT_NE(segment.node, best);
  for (const auto& sample : segment.samples) {
    EXPECT_GE(grown.clearance(sample.position), config.collision_radius_m - 0.05)
        << sample.position.transpose();
  }
  EXPECT_EQ(planner.counters().at("closed_branch_updates"), 1u);
}

struct StruckTree {
  std::size_t infeasible = 0;     // lost nodes the obstacle made infeasible
  std::size_t lost_feasible = 0;  // lost nodes that were still feasible
  std::size_t carriable = 0;      // of those, ones a remaining node could carry
  uint64_t rescued = 0;
};
StruckTree strike_tree(bool rescue_orphans) {
  PlannerConfig config = small_vehicle();
  config.local_sampling = false;
  config.rescue_orphans = rescue_orphans;
  ClearedSpaceTree grown(config);
  Planner& planner = grown.planner();
  std::map<NodeId, Eigen::Vector3d> before;
  for (const NodeId id : planner.tree().breadth_first()) {
    before[id] = planner.tree().node(id).pose.position;
  }
  grown.strike();
  testing::expect_valid_tree(planner.tree());

  StruckTree out;
  for (const auto& [id, position] : before) {
    if (planner.tree().contains(id)) continue;
    if (grown.clearance(position) < config.collision_radius_m) {
      ++out.infeasible;
      continue;
    }
    ++out.lost_feasible;
    for (const NodeId other :
         planner.tree().index().within(position, config.max_edge_length_m, 1000)) {
      if (planner.segment_is_free(planner.tree().node(other).pose.position, position)) {
        ++out.carriable;
        break;
      }
    }
  }
  EXPECT_EQ(planner.counters().at("infeasible_removed"), out.infeasible + out.lost_feasible);
  const auto rescued = planner.counters().find("orphans_rescued");
  out.rescued = rescued == planner.counters().end() ? 0 : rescued->second;
  return out;
}

TEST(Planner, AnObstacleTakesOnlyTheNodesWithNowhereElseToGo) {
  const StruckTree struck = strike_tree(true);
  EXPECT_GT(struck.infeasible, 0u) << "the obstacle struck the tree";
  EXPECT_GT(struck.rescued, 0u);
  EXPECT_EQ(struck.carriable, 0u) << "no node was lost that a remaining node could carry";
}

TEST(Planner, WithoutRescueAnInfeasibleNodeTakesItsSubtree) {
  const StruckTree struck = strike_tree(false);
  EXPECT_GT(struck.infeasible, 0u);
  EXPECT_EQ(struck.rescued, 0u);
  // The feasible nodes below the struck ones go with them (with rescue the
  // same strike loses none: 4 infeasible and 1 feasible against 4 and 0).
  EXPECT_GT(struck.lost_feasible, 0u);
  const StruckTree rescued = strike_tree(true);
  EXPECT_GT(struck.infeasible + struck.lost_feasible, rescued.infeasible + rescued.lost_feasible);
}

TEST(Planner, AnUpdateLeavesNoInfeasibleSegmentHoweverFarFromTheVehicle) {
  PlannerConfig config = small_vehicle();
  config.local_sampling = false;
  ClearedSpaceTree grown(config);
  Planner& planner = grown.planner();
  const PlanningTree& tree = planner.tree();
  const Eigen::Vector3d vehicle = tree.node(tree.root()).pose.position;
  // Among the tree's far nodes, farther than the update radius and a
  // segment from the vehicle: a frame's changes reach as far as its range.
  const Eigen::Vector3d far_centre(3.5, 3.5, 4.5);
  ASSERT_GT((far_centre - vehicle).norm() - 0.5, config.update_radius_m + config.max_edge_length_m);
  const auto struck_segments = [&] {
    std::size_t struck = 0;
    for (const NodeId id : tree.breadth_first()) {
      if (id == tree.root()) continue;
      const TreeNode& node = tree.node(id);
      struck += !planner.segment_is_free(tree.node(node.parent).pose.position, node.pose.position);
    }
    return struck;
  };
  const auto rechecked = [&] { return count_of(planner, "segments_rechecked"); };
  planner.update();
  const uint64_t before = rechecked();
  planner.update();
  EXPECT_EQ(rechecked(), before) << "nothing changed, nothing to check";
  grown.strike_at(far_centre, 0.5, /*update=*/false);
  ASSERT_GT(struck_segments(), 0u) << "the obstacle struck the tree";
  planner.update();
  EXPECT_EQ(struck_segments(), 0u);
  EXPECT_GT(rechecked(), before);
  testing::expect_valid_tree(tree);
}

TEST(Planner, NodesKeepAMarginWhereTheyAreMadeAndStayWhileTheRadiusHolds) {
  PlannerConfig config = small_vehicle();
  config.local_sampling = false;
  config.node_clearance_margin_m = 0.3;
  ClearedSpaceTree grown(config);
  Planner& planner = grown.planner();
  struct Before {
    Eigen::Vector3d position;
    NodeId parent;
  };
  std::map<NodeId, Before> before;
  for (const NodeId id : planner.tree().breadth_first()) {
    const TreeNode& node = planner.tree().node(id);
    before[id] = {node.pose.position, node.parent};
    if (id == planner.tree().root()) continue;
    EXPECT_GE(grown.clearance(node.pose.position), 0.4 + 0.3) << node.pose.position.transpose();
  }
  ASSERT_GT(before.size(), 100u);

  grown.strike();
  std::size_t kept_within_margin = 0;
  for (const auto& [id, node] : before) {
    const double clearance = grown.clearance(node.position);
    if (planner.tree().contains(id)) {
      kept_within_margin += clearance < 0.4 + 0.3;
      continue;
    }
    // Lost: infeasible itself, or its old segment is, or its parent went.
    const bool segment_free =
        planner.tree().contains(node.parent) &&
        planner.segment_is_free(planner.tree().node(node.parent).pose.position, node.position);
    EXPECT_TRUE(clearance < 0.4 || !segment_free) << node.position.transpose();
  }
  EXPECT_GT(kept_within_margin, 0u) << "nodes closer than the margin stay while the radius holds";
}

TEST(Planner, ASegmentFoundFreeKeepsTheRadiusAtEveryPointOfIt) {
  // Sphere tracing steps by the distance left over the radius, less what
  // the field's voxel-centre distances can be off by: with steps too long,
  // voxels within the radius were passed (at 0.3 m field voxels, 0.30 m
  // from an obstacle). A check step far below the voxel leaves no other
  // way to pass them.
  PlannerConfig config = small_vehicle();
  config.collision_check_step_m = 0.002;
  ClearedSpaceTree grown(config, /*field_voxel_m=*/0.3);
  grown.strike_at({1.5, 0.0, 3.0}, 0.6, /*update=*/false);
  const Planner& planner = grown.planner();
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> around(-2.5, 2.5);
  int free_segments = 0;
  for (int i = 0; i < 4000; ++i) {
    const Eigen::Vector3d from(1.5 + around(rng), around(rng), 3.0 + 0.4 * around(rng));
    const Eigen::Vector3d to(1.5 + around(rng), around(rng), 3.0 + 0.4 * around(rng));
    if (grown.clearance(from) < config.collision_radius_m) continue;
    if (!planner.segment_is_free(from, to)) continue;
    ++free_segments;
    const double length = (to - from).norm();
    for (double s = 0.0; s <= length; s += 0.001) {
      const Eigen::Vector3d p = from + (to - from) * (s / length);
      ASSERT_GE(grown.clearance(p), config.collision_radius_m)
          << "from " << from.transpose() << " to " << to.transpose() << " at " << s;
    }
  }
  EXPECT_GT(free_segments, 1000);
}

// A vehicle that takes off below the bounds' floor (or drifted out of them)
// flies back in: an extension may start outside them, and the segment in.
TEST(Planner, AVehicleOutsideTheBoundsIsLedBackIn) {
  PlannerConfig config = small_vehicle();
  config.local_sampling = false;
  map::VolumetricMap map(map::MapConfig{},
                         {.max_distance_m = 1.0, .unknown_is_obstacle = true, .voxel_size_m = 0.1});
  const Eigen::Vector3d start(0, 0, 0.3);
  map.distance_field().add_clearing_sphere({0, 0, 3}, 6.0);
  PlanningSpace space = ClosedLoop::space();
  space.bounds_min = {-4, -4, 0.5};
  space.bounds_max = {4, 4, 5.5};
  Planner planner(config, map.tsdf(), map.distance_field(), space, 9);
  planner.start({start, 0.0});
  EXPECT_GT(planner.expand(50), 0);
  const Segment segment = planner.next();
  EXPECT_EQ(segment.reason, SegmentReason::kNormal);
  ASSERT_FALSE(segment.samples.empty());
  const Eigen::Vector3d end = segment.samples.back().position;
  EXPECT_TRUE((end.array() >= space.bounds_min.array()).all() &&
              (end.array() <= space.bounds_max.array()).all())
      << end.transpose();
  testing::expect_valid_tree(planner.tree());
  for (const NodeId id : planner.tree().breadth_first()) {
    if (id == planner.tree().root()) continue;
    EXPECT_GE(planner.tree().node(id).pose.position.z(), 0.5) << "nodes lie inside the bounds";
  }
}

// Every edge passes the check next() and the update apply, with rewiring
// (its candidates are checked) and without (the extension alone).
TEST(Planner, APointVehicleStillKeepsOutOfObstacles) {
  for (const bool rewiring : {true, false}) {
    SCOPED_TRACE(rewiring ? "rewiring" : "no rewiring");
    PlannerConfig config = small_vehicle();
    config.collision_radius_m = 0.0;
    config.local_sampling = false;
    config.rewiring = rewiring;
    ClearedSpaceTree grown(config);
    grown.strike();
    Planner& planner = grown.planner();
    planner.expand(300);
    const PlanningTree& tree = planner.tree();
    std::size_t checked = 0;
    for (const NodeId id : tree.breadth_first()) {
      const TreeNode& node = tree.node(id);
      if (id == tree.root()) continue;
      ++checked;
      EXPECT_GT(grown.clearance(node.pose.position), 0.0) << node.pose.position.transpose();
      EXPECT_TRUE(
          planner.segment_is_free(tree.node(node.parent).pose.position, node.pose.position));
    }
    EXPECT_GT(checked, 300u);
  }
}

// A tree discarded after every step, grown by global sampling alone: with
// no expansion after a step, the next one backs off.
PlannerConfig discarding_small_vehicle() {
  PlannerConfig config = small_vehicle();
  config.persistent_tree = false;
  config.local_sampling = false;
  return config;
}

TEST(Planner, BackTrackingNeverFliesAWayBackTheMapHasClosedSince) {
  const PlannerConfig config = discarding_small_vehicle();
  ClearedSpaceTree grown(config);
  Planner& planner = grown.planner();
  const Segment out = planner.next();
  ASSERT_EQ(out.reason, SegmentReason::kNormal);
  const Eigen::Vector3d from = out.samples.front().position;
  const Eigen::Vector3d to = out.samples.back().position;
  // Just behind the pose it flew from: that pose is now within the radius.
  grown.strike_at(from - 0.3 * (to - from).normalized(), 0.1, /*update=*/false);
  ASSERT_LT(grown.clearance(from), config.collision_radius_m);
  ASSERT_GE(grown.clearance(to), config.collision_radius_m);
  ASSERT_FALSE(planner.segment_is_free(to, from));

  // The discarded tree offers nothing: back-tracking.
  const Segment back = planner.next();
  EXPECT_EQ(back.reason, SegmentReason::kBacktracking);
  for (const auto& sample : back.samples) {
    EXPECT_GE(grown.clearance(sample.position), config.collision_radius_m)
        << sample.position.transpose();
  }
  EXPECT_EQ(planner.counters().at("backtracks_closed"), 1u);
}

TEST(Planner, AWayBackOverAClosedPoseIsFlownAnEdgeAtATime) {
  const PlannerConfig config = discarding_small_vehicle();
  ClearedSpaceTree grown(config);
  Planner& planner = grown.planner();
  // Flown until the last two segments bend enough that a small sphere can
  // close the pose between them and leave the way past it open, and the
  // way back to the pose before is longer than an edge.
  std::vector<Eigen::Vector3d> poses{ClearedSpaceTree::kStart};
  Eigen::Vector3d beside;
  const auto bends_enough = [&] {
    if (poses.size() < 3) return false;
    const Eigen::Vector3d& before = poses[poses.size() - 3];
    const Eigen::Vector3d& between = poses[poses.size() - 2];
    const Eigen::Vector3d& here = poses.back();
    const Eigen::Vector3d way = (before - here).normalized();
    const Eigen::Vector3d foot = here + way * way.dot(between - here);
    if ((before - here).norm() <= config.max_edge_length_m + 0.1) return false;
    if ((between - foot).norm() < 0.35) return false;
    beside = between + 0.3 * (between - foot).normalized();
    return true;
  };
  for (int step = 0; step < 20 && !bends_enough(); ++step) {
    if (step > 0) planner.expand(300);
    const Segment out = planner.next();
    ASSERT_EQ(out.reason, SegmentReason::kNormal);
    poses.push_back(out.samples.back().position);
  }
  ASSERT_TRUE(bends_enough()) << "no bend found in 20 segments";
  const Eigen::Vector3d before = poses[poses.size() - 3];
  const Eigen::Vector3d between = poses[poses.size() - 2];
  const Eigen::Vector3d here = poses.back();
  grown.strike_at(beside, 0.1, /*update=*/false);
  ASSERT_LT(grown.clearance(between), config.collision_radius_m);
  ASSERT_FALSE(planner.segment_is_free(here, between));
  ASSERT_TRUE(planner.segment_is_free(here, before));

  const Eigen::Vector3d way = (before - here).normalized();
  const Segment first = planner.next();
  ASSERT_EQ(first.reason, SegmentReason::kBacktracking);
  EXPECT_NEAR((first.samples.back().position - here).norm(), config.max_edge_length_m, 1e-6)
      << "one edge of the way, not all of it";
  EXPECT_LT((first.samples.back().position - (here + way * config.max_edge_length_m)).norm(), 1e-6);
  const Segment second = planner.next();
  ASSERT_EQ(second.reason, SegmentReason::kBacktracking);
  EXPECT_LT((second.samples.back().position - before).norm(), 1e-6)
      << "then the rest of the way, to the pose before the closed one";
  for (const Segment* segment : {&first, &second}) {
    for (const auto& sample : segment->samples) {
      const Eigen::Vector3d off = sample.position - here;
      EXPECT_LT((off - way * way.dot(off)).norm(), 1e-6) << "along the open way";
      EXPECT_GE(grown.clearance(sample.position), config.collision_radius_m);
    }
  }
  EXPECT_EQ(planner.counters().at("backtracks_closed"), 1u);
  EXPECT_EQ(planner.counters().at("backtracks"), 2u);
}

// The flown path is kept to its latest max_backtrack_poses: back-tracking
// returns that far, then looks around where it is.
TEST(Planner, BackTrackingReturnsOnlyAsFarAsThePosesItKeeps) {
  for (const uint32_t kept : {2u, 10'000u}) {
    PlannerConfig config = discarding_small_vehicle();
    config.max_backtrack_poses = kept;
    config.min_nodes_to_finish = 1'000'000;
    ClearedSpaceTree grown(config);
    Planner& planner = grown.planner();
    std::vector<Eigen::Vector3d> poses{ClearedSpaceTree::kStart};
    for (int step = 0; step < 4; ++step) {
      if (step > 0) planner.expand(300);
      const Segment out = planner.next();
      ASSERT_EQ(out.reason, SegmentReason::kNormal);
      poses.push_back(out.samples.back().position);
    }
    // Without expansions the discarded tree offers nothing: back the way
    // it came, pose by pose while it keeps them.
    for (std::size_t back = 1; back <= 3; ++back) {
      const Segment segment = planner.next();
      ASSERT_EQ(segment.reason, SegmentReason::kBacktracking) << kept << " kept, step " << back;
      const Eigen::Vector3d& expected = poses[poses.size() - 1 - std::min<std::size_t>(back, kept)];
      EXPECT_LT((segment.samples.back().position - expected).norm(), 1e-6)
          << kept << " kept, step back " << back;
    }
    EXPECT_EQ(planner.counters().at("backtracks"), std::min(kept, 3u));
    EXPECT_EQ(planner.counters().count("look_arounds") ? planner.counters().at("look_arounds") : 0,
              3u - std::min(kept, 3u));
  }
}

// A vehicle sent on from a pose the latest frames put within the collision
// radius cannot fly back to it: that pose goes, and its other branches hang
// from the nodes in reach that score best from the new root.
TEST(Planner, ARootWhoseWayBackClosedHandsItsBranchesToTheBestNodesInReach) {
  PlannerConfig config = small_vehicle();
  // Rewired, the first node grown carries every other: the root keeps one
  // branch.
  config.rewiring = false;
  const ValueFunction values(config);
  const MotionModel motion(config);
  std::size_t rehung = 0;
  for (int side = 0; side < 8; ++side) {
    ClearedSpaceTree grown(config);
    Planner& planner = grown.planner();
    const PlanningTree& tree = planner.tree();
    const NodeId old_root = tree.root();
    const Eigen::Vector3d here = tree.node(old_root).pose.position;
    const std::vector<NodeId> branches = tree.node(old_root).children;
    ASSERT_GT(branches.size(), 1u);
    std::map<NodeId, std::vector<NodeId>> kept_before;
    for (const NodeId id : tree.breadth_first()) kept_before[id] = tree.index().neighbourhood(id);
    const double angle = side * std::numbers::pi / 4.0;
    const Eigen::Vector3d towards(std::cos(angle), std::sin(angle), 0.0);
    grown.strike_at(here + 0.4 * towards, 0.1, /*update=*/false);
    ASSERT_LT(grown.clearance(here), config.collision_radius_m) << side;

    ASSERT_EQ(planner.next().reason, SegmentReason::kNormal) << side;
    ASSERT_FALSE(tree.contains(old_root)) << "side " << side;
    testing::expect_valid_tree(tree);
    // Branches were hung in order; those after one were not yet in reach of it.
    std::set<NodeId> later(branches.begin(), branches.end());
    for (const NodeId branch : branches) {
      later.erase(branch);
      if (branch == tree.root() || !tree.contains(branch)) continue;
      ++rehung;
      const TreeNode& hung = tree.node(branch);
      EXPECT_TRUE(
          planner.segment_is_free(tree.node(hung.parent).pose.position, hung.pose.position));
      const std::vector<NodeId> kept_after = tree.index().neighbourhood(branch);
      for (const NodeId other : kept_before.at(branch)) {
        if (std::find(kept_after.begin(), kept_after.end(), other) == kept_after.end()) continue;
        if (!tree.contains(other) || tree.is_ancestor(branch, other)) continue;
        if (std::any_of(later.begin(), later.end(), [&](NodeId next) {
              return tree.contains(next) && tree.is_ancestor(next, other);
            })) {
          continue;
        }
        const TreeNode& candidate = tree.node(other);
        if (!planner.segment_is_free(candidate.pose.position, hung.pose.position)) continue;
        const double score =
            values.extend(candidate, hung.gain, motion.execution_time(candidate.pose, hung.pose))
                .score;
        EXPECT_LE(score, hung.score + 1e-9)
            << "side " << side << ": branch " << branch << " hangs from " << hung.parent
            << " although node " << other << " scores better from the new root";
      }
    }
  }
  EXPECT_GT(rehung, 0u) << "no branch was hung elsewhere";
}

}  // namespace
}  // namespace ipp::planning
