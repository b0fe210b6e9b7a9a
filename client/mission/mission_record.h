#pragma once

#include <Eigen/Core>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "ipp/v1/stats.pb.h"
#include "mission_spec.h"
#include "sim_backend/evaluation.h"
#include "sim_backend/top_view.h"

namespace ipp::client {

// One evaluation tick.
struct MetricsRow {
  double sim_time_s = 0.0;
  double wall_time_s = 0.0;
  sim::MapQuality quality;
  double distance_m = 0.0;
  uint32_t tree_size = 0;
};

// The true (flown) state at one flight step.
struct TrajectoryRow {
  double sim_time_s = 0.0;
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  double yaw_rad = 0.0;
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();
  int segment = 0;
};

// Everything a finished (or failed) mission leaves behind.
struct MissionRecord {
  MissionSpec spec;
  std::string server;
  std::string session_id;
  std::vector<MetricsRow> metrics;
  std::vector<TrajectoryRow> trajectory;
  double sim_time_s = 0.0;
  double wall_time_s = 0.0;
  // Wall time spent evaluating the map (QueryMap), part of wall_time_s.
  double evaluation_wall_s = 0.0;
  double distance_m = 0.0;
  bool collided = false;
  double collision_time_s = 0.0;
  Eigen::Vector3d collision_point = Eigen::Vector3d::Zero();
  // The planner reported nothing left to gain.
  bool finished = false;
  // Why the mission stopped early when the server or the world failed it
  // once its session existed, or a signal stopped it; empty when it ran to
  // its end. The record then holds what was flown and measured until then.
  std::string failure;
  std::map<std::string, int> segments_by_reason;
  double max_speed_mps = 0.0;
  double max_tracking_error_m = 0.0;
  uint64_t frames_sent = 0;
  // Outages of the link to the server ridden out.
  int link_recoveries = 0;
  // Missing when the server failed the mission and was gone.
  std::optional<ipp::v1::SessionStats> final_stats;
  // The world from above, for the path plot.
  sim::HeightMap top_view;
  // The ground-truth surface points and the map there at the last
  // evaluation, and the truncation distance that caps the errors.
  std::vector<Eigen::Vector3d> surface_points;
  std::vector<sim::MapSample> final_surface_samples;
  double truncation_m = 0.0;
};

}  // namespace ipp::client
