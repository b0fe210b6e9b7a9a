#pragma once

#include <mujoco/mujoco.h>

#include <Eigen/Geometry>

#include <optional>
#include <string>

namespace ipp::sim {

struct VehicleSpec {
  // Physical collision sphere of the MAV.
  double collision_radius_m = 1.2;
  // Camera: vertical field of view, as MuJoCo's fovy.
  double vertical_fov_deg = 73.7;
};

// A user's MJCF world of static geoms with the simulator's MAV added: a
// mocap body carrying a forward-looking camera (optical axis along body x)
// and a collision probe. The user's file needs no edits.
class MujocoWorld {
 public:
  // Throws std::runtime_error with MuJoCo's message when the file does not
  // load.
  MujocoWorld(const std::string& mjcf_path, const VehicleSpec& vehicle = {});
  ~MujocoWorld();
  MujocoWorld(const MujocoWorld&) = delete;
  MujocoWorld& operator=(const MujocoWorld&) = delete;

  const mjModel* model() const { return model_; }
  mjData* data() const { return data_; }
  int camera_id() const { return camera_id_; }

  // Places the MAV body (position, body-to-world rotation) and updates
  // kinematics.
  void set_vehicle_pose(const Eigen::Vector3d& position, const Eigen::Quaterniond& orientation);

  // Distance along the unit `direction` to the nearest world geom, ignoring
  // the MAV's own; nothing when the ray hits nothing.
  std::optional<double> ray(const Eigen::Vector3d& origin, const Eigen::Vector3d& direction) const;

 private:
  mjModel* model_ = nullptr;
  mjData* data_ = nullptr;
  int camera_id_ = -1;
  int vehicle_body_ = -1;
  int mocap_id_ = -1;
};

// Makes MuJoCo report errors by throwing instead of waiting on stdin.
void install_mujoco_error_handler();

}  // namespace ipp::sim
