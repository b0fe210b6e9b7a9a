#include "session_scales.h"

#include <fmt/format.h>

#include <cmath>
#include <numbers>
#include <string>

#include "config_conversion.h"
#include "map/occupancy_layer.h"
#include "map/voxel_grid.h"
#include "planning/motion_model.h"
#include "request_error.h"

namespace ipp::service {
namespace {

// The distance field reaches a little beyond the clearance of new nodes, so
// that sphere tracing along segments takes long steps.
constexpr double kDistanceFieldReserveM = 0.5;

// TSDF voxels along a distance-field voxel's edge: each obstacle test of a
// field voxel reads the cube of them.
constexpr int kMaxCoarsening = 16;
// Distance checks along one edge; an expansion checks an edge for each
// sample it draws, each parent it considers and each rewiring it tries.
constexpr double kMaxChecksPerEdge = 100'000.0;
// Distance checks of one expansion at most, so that one expansion (which
// holds the session's map) stays well under a second.
constexpr double kMaxChecksPerExpansion = 1e7;
// Node ids the planning tree keeps as its nodes' neighbourhoods: up to
// max_parent_candidates for each of max_tree_nodes.
constexpr double kMaxKeptNeighbours = 5e7;

std::string metres(double value) {
  return format_number(value) + " m";
}

// How much farther than its depth the image's farthest corner pixel sees.
double corner_stretch(const ipp::v1::CameraIntrinsics& intrinsics) {
  const double corner_x =
      std::max(intrinsics.cx_px(), intrinsics.width_px() - intrinsics.cx_px()) / intrinsics.fx_px();
  const double corner_y =
      std::max(intrinsics.cy_px(), intrinsics.height_px() - intrinsics.cy_px()) /
      intrinsics.fy_px();
  return std::sqrt(1.0 + corner_x * corner_x + corner_y * corner_y);
}

}  // namespace

map::DistanceFieldConfig distance_config(const ipp::v1::SessionConfig& config) {
  const auto& planner = config.planner();
  return {.max_distance_m = planner.collision_radius_m() + planner.node_clearance_margin_m() +
                            kDistanceFieldReserveM,
          .unknown_is_obstacle = true,
          .voxel_size_m = config.map().distance_field_voxel_size_m()};
}

void validate_session_scales(const ipp::v1::SessionConfig& config) {
  const auto& map = config.map();
  const auto& planner = config.planner();
  const double voxel = map.voxel_size_m();
  const double coarsening = std::floor(map.distance_field_voxel_size_m() / voxel + 1e-6);
  require_field(coarsening <= kMaxCoarsening, "config.map.distance_field_voxel_size_m",
                "must be below " + std::to_string(kMaxCoarsening + 1) +
                    " x map.voxel_size_m (the field rounds down to whole map voxels)");
  // Weights saturate at max_weight: at or below the epsilon, every voxel
  // would stay unknown however often it was seen.
  require_field(map.max_weight() > map.unknown_weight_epsilon(), "config.map.max_weight",
                "must be above unknown_weight_epsilon (" +
                    format_number(map.unknown_weight_epsilon()) +
                    "), or no voxel would ever count as observed");
  // Likewise a surface voxel would stay below a threshold above the cap,
  // worth seeing again however often it was seen: a session that never
  // finishes.
  require_field(planner.gain() != ipp::v1::GAIN_KIND_VOXEL_CONFIDENCE ||
                    planner.confidence_weight_threshold() <= map.max_weight(),
                "config.planner.confidence_weight_threshold",
                "must be at most map.max_weight (" + format_number(map.max_weight()) +
                    "), or no surface voxel would ever count as confident");
  // A persistent tree never holds more than max_tree_nodes, which the
  // finish waits to see grown without value: a session that never finishes.
  require_field(
      !planner.persistent_tree() || planner.min_nodes_to_finish() <= planner.max_tree_nodes(),
      "config.planner.min_nodes_to_finish",
      "must be at most max_tree_nodes (" + std::to_string(planner.max_tree_nodes()) +
          ") with a persistent tree, or the tree could never hold enough to finish");
  const double field_voxel = std::max(1.0, coarsening) * voxel;
  const double field_reach = map::DistanceField::kMaxVoxels * field_voxel;
  require_field(
      distance_config(config).max_distance_m <= field_reach, "config.planner.collision_radius_m",
      "with node_clearance_margin_m and a " + metres(kDistanceFieldReserveM) +
          " reserve, must fit in the distance field's " +
          std::to_string(map::DistanceField::kMaxVoxels) + " voxels (" + metres(field_reach) + ")");
  require_field(planner.clearing_radius_m() <= field_reach, "config.planner.clearing_radius_m",
                "must fit in the distance field's " +
                    std::to_string(map::DistanceField::kMaxVoxels) + " voxels (" +
                    metres(field_reach) + ")");
  const double checks_per_edge = planner.max_edge_length_m() / planner.collision_check_step_m();
  require_field(checks_per_edge <= kMaxChecksPerEdge, "config.planner.collision_check_step_m",
                "must be at least max_edge_length_m / " +
                    std::to_string(static_cast<int>(kMaxChecksPerEdge)));
  require_field(
      (planner.sample_attempts() + 2.0 * planner.max_parent_candidates()) * checks_per_edge <=
          kMaxChecksPerExpansion,
      "config.planner.sample_attempts",
      "plus twice max_parent_candidates, times the checks along an edge "
      "(max_edge_length_m / collision_check_step_m), must be at most " +
          fmt::format("{:g}", kMaxChecksPerExpansion) + " (the distance checks of one expansion)");
  require_field(static_cast<double>(planner.max_tree_nodes()) * planner.max_parent_candidates() <=
                    kMaxKeptNeighbours,
                "config.planner.max_tree_nodes",
                "times max_parent_candidates must be at most " +
                    std::to_string(static_cast<long>(kMaxKeptNeighbours)) +
                    " (the neighbourhoods the tree keeps)");
}

void require_session_scales_within(const ipp::v1::SessionConfig& config,
                                   const ipp::v1::CameraModel& camera, const ServerLimits& limits) {
  const auto& map = config.map();
  const auto& planner = config.planner();
  const double voxel = map.voxel_size_m();
  require_within_limit(camera.max_range_m() <= limits.max_range_voxels * voxel,
                       "camera.max_range_m",
                       "exceeds the server limit of " + std::to_string(limits.max_range_voxels) +
                           " map voxels (" + metres(limits.max_range_voxels * voxel) + ")");
  // Whatever the camera's orientation, its view lies in the ball of the far
  // corners' distance, whose box each frame's view box stays within.
  const double reach = (camera.max_range_m() + map.truncation_voxels() * voxel) *
                       corner_stretch(camera.intrinsics());
  const double box_blocks = std::pow(2.0 * reach / (map::kBlockSide * voxel) + 2.0, 3);
  require_within_limit(box_blocks <= limits.max_frame_blocks, "camera.max_range_m",
                       "with the camera's field of view, a frame may reach " +
                           fmt::format("{:.3g}", box_blocks) +
                           " map blocks, over the server limit of " +
                           std::to_string(limits.max_frame_blocks) + " (max_frame_blocks)");
  require_within_limit(
      planner.max_tree_nodes() <= limits.max_tree_nodes, "config.planner.max_tree_nodes",
      "exceeds the server limit of " + std::to_string(limits.max_tree_nodes) + " (max_tree_nodes)");
  require_within_limit(planner.best_path_rechecks() <= limits.max_best_path_rechecks,
                       "config.planner.best_path_rechecks",
                       "exceeds the server limit of " +
                           std::to_string(limits.max_best_path_rechecks) +
                           " (max_best_path_rechecks)");
  // The longest segment: a full edge, after a half turn when back-tracking.
  const planning::MotionModel motion(from_proto(planner));
  const planning::Pose4 start{};
  const planning::Pose4 turned{start.position, std::numbers::pi};
  const planning::Pose4 edge{Eigen::Vector3d(planner.max_edge_length_m(), 0.0, 0.0),
                             std::numbers::pi};
  const double longest_s =
      motion.execution_time(start, turned) + motion.execution_time(start, edge);
  const double points = longest_s / planner.trajectory_sample_period_s() + 3.0;
  require_within_limit(
      points <= limits.max_trajectory_points, "config.planner.trajectory_sample_period_s",
      "would give segments of up to " + fmt::format("{:.3g}", points) +
          " points, over the server limit of " + std::to_string(limits.max_trajectory_points));
}

double frame_reach_m(const ipp::v1::Session& description,
                     const ipp::v1::CameraIntrinsics& intrinsics) {
  const auto& camera = description.camera();
  // Hits lie up to the range deep (farther at the corners; misses end
  // short of it, OccupancyLayer::integrate), from the camera's mount, and
  // the TSDF's voxels up to a truncation behind them, which a converted
  // export writes too.
  const auto& map_config = description.config().map();
  const double rays =
      (camera.max_range_m() + map_config.truncation_voxels() * map_config.voxel_size_m()) *
      corner_stretch(intrinsics);
  const auto& mount = camera.body_to_camera().position_m();
  const double offset =
      std::sqrt(mount.x() * mount.x() + mount.y() * mount.y() + mount.z() * mount.z());
  const double reach =
      map::OccupancyLayer::kReachVoxels * description.config().map().voxel_size_m() - rays - offset;
  // In tenths of millimetres, so that messages read as short as they are.
  return std::floor(reach * 1e4) / 1e4;
}

void validate_frame_reach(const ipp::v1::Session& description) {
  const double reach = frame_reach_m(description, description.camera().intrinsics());
  const std::string octomap = "the session's OctoMap reaches " +
                              format_number(map::OccupancyLayer::kReachVoxels) + " voxels of " +
                              metres(description.config().map().voxel_size_m());
  // The camera's fault, not the bounds', where no bounds could do.
  require_field(reach > 0.0, "camera",
                "casts rays beyond the OctoMap from anywhere: " + octomap +
                    ", less its rays (max_range_m, more at the corners of a wide view, and the "
                    "truncation behind) and its mount's offset");
  const auto& box = description.bounds();
  for (const auto& corner : {box.min_m(), box.max_m()}) {
    for (const double coordinate : {corner.x(), corner.y(), corner.z()}) {
      require_field(std::abs(coordinate) <= reach, "bounds",
                    "must lie within " + metres(reach) + " of the origin along each axis: " +
                        octomap + ", less the camera's rays and mount");
    }
  }
}

}  // namespace ipp::service
