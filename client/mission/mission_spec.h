#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <string>

namespace ipp::client {

struct AxisBox {
  Eigen::Vector3d min = Eigen::Vector3d::Zero();
  Eigen::Vector3d max = Eigen::Vector3d::Zero();
};

struct CameraSpec {
  int width_px = 640;
  int height_px = 480;
  double vertical_fov_deg = 73.7;
  double max_range_m = 5.0;
  double rate_hz = 3.0;  // the paper's simulated sensor
  // z + N(k z^2, k z^2); 0 turns depth noise off.
  double depth_noise_coefficient = 0.0024;
};

struct PoseNoiseSpec {
  double position_m = 0.05;
  double roll_pitch_deg = 1.5;
  double yaw_deg = 5.0;
};

struct EvaluationSpec {
  double interval_s = 10.0;
  double surface_spacing_m = 0.1;
  double volume_spacing_m = 0.25;
  double top_view_cell_m = 0.2;
};

// A mission file (YAML), resolved: paths absolute, defaults filled in.
struct MissionSpec {
  std::string source_path;
  std::string scene_path;
  Eigen::Vector3d start_position = Eigen::Vector3d::Zero();
  double start_yaw_rad = 0.0;
  AxisBox bounds;
  AxisBox target;  // bounds unless given
  double duration_s = 600.0;
  std::string planner = "reconstruction";
  // `planner_config:` and `map_config:` handed to the server as config_yaml.
  std::string config_yaml;
  uint64_t seed = 1;
  bool real_time = false;
  // Lock-step: expansions the server spends per simulated second flown.
  double expansions_per_s = 30.0;
  // The simulated body. The planner's 1.2 m collision radius keeps 0.6 m
  // over it: the paper's pose noise alone (5 degrees of yaw) misplaces a
  // surface seen 5 m away by 0.44 m.
  double vehicle_collision_radius_m = 0.6;
  double step_s = 0.05;  // flight and collision-check period
  CameraSpec camera;
  PoseNoiseSpec pose_noise;
  EvaluationSpec evaluation;
};

// Throws std::runtime_error naming the file and the offending key.
MissionSpec load_mission(const std::string& path);

// Checks what a mission's values imply together, each valid on its own,
// before anything is built: the ground truth's free-space samples over the
// target, the top view's cells over the bounds, the trajectory's rows and
// the evaluations over the duration, a depth frame against the message
// limit, and the bounds against the server's default limits. Called by
// load_mission, and again after options override the file. Throws
// std::runtime_error naming the file and the key to change.
void check_mission_scales(const MissionSpec& spec);

}  // namespace ipp::client
