#pragma once

#include <cstdint>
#include <numbers>

namespace ipp::planning {

// Numbered like the wire enums so that conversions stay trivial.
enum class GainKind { kUnknownVolume = 1, kSurfaceFrontier, kVoxelConfidence, kReconstruction };
enum class CostKind { kExecutionTime = 1, kPathLength };
enum class ValueKind { kLinear = 1, kExponential, kGlobalNormalization };

// Parameters of the planner; defaults are the paper's (Tables III and IV).
struct PlannerConfig {
  GainKind gain = GainKind::kReconstruction;
  CostKind cost = CostKind::kExecutionTime;
  ValueKind value = ValueKind::kGlobalNormalization;
  bool persistent_tree = true;
  bool local_sampling = true;
  bool rewiring = true;
  uint32_t local_sampling_count = 10;
  double local_sampling_radius_m = 1.5;
  double update_radius_m = 3.0;
  double max_edge_length_m = 1.5;
  // The nearest nodes a new node weighs as parents. Rewiring and
  // reattachment weigh a node's kept neighbourhood of as many, which holds
  // the node itself: one fewer others (with 1, none; README).
  uint32_t max_parent_candidates = 20;
  double collision_radius_m = 1.2;
  double collision_check_step_m = 0.05;
  // Extra clearance of new nodes over collision_radius_m (proto field 31).
  double node_clearance_margin_m = 0.0;
  double clearing_radius_m = 2.0;
  double max_velocity_mps = 1.0;
  double max_acceleration_mps2 = 1.0;
  double max_yaw_rate_radps = std::numbers::pi / 2.0;
  double linear_alpha = 3.0;
  double exponential_lambda = 0.5;
  double min_impact_factor = 0.01;
  double ray_subsampling_factor = 3.0;
  uint32_t yaw_sections = 12;
  double confidence_weight_threshold = 0.4;
  uint32_t max_tree_nodes = 20000;
  double trajectory_sample_period_s = 0.1;
  uint32_t min_nodes_to_finish = 200;
  uint32_t sample_attempts = 20;
  double refresh_share = 1.0;
  double global_sampling_margin_m = 0.0;
  bool rescue_orphans = false;
  // Before a branch is chosen, gains on the path to the best node that were
  // computed before the latest map update are computed again, at most this
  // many per segment (0: never): update() refreshes gains only within
  // update_radius_m of the vehicle.
  uint32_t best_path_rechecks = 0;
  // The exponential value's discount by the cost from the root rather than
  // the node's own (proto field 33).
  bool exponential_accumulated_cost = false;
  // The flown path kept for back-tracking, the latest poses (proto field 34).
  uint32_t max_backtrack_poses = 10000;
};

}  // namespace ipp::planning
