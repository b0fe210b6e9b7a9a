#pragma once

#include <mujoco/mujoco.h>

#include <Eigen/Geometry>

#include <optional>
#include <string>

namespace ipp::sim {

inline constexpr int kVehicleGeomGroup = 5;

struct VehicleSpec {
  // Physical collision sphere of the MAV.
  double collision_radius_m = 1.2;
  // Camera: vertical field of view, as MuJoCo's fovy.
  double vertical_fov_deg = 73.7;
};

// A user's MJCF world of static geoms with the simulator's MAV added: a
// free body carrying a forward-looking camera (optical axis along body x) and
// a collision sphere (geom group kVehicleGeomGroup, hidden from the camera).
// The MAV is placed kinematically, never simulated; MuJoCo's collision
// detection reports when its sphere touches the world. The user's file needs
// no edits.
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
  // The radius of the MAV's collision sphere, as the model holds it.
  double collision_radius_m() const { return model_->geom_size[3 * vehicle_geom_]; }

  // Places the MAV body (position, body-to-world rotation) and updates
  // kinematics.
  void set_vehicle_pose(const Eigen::Vector3d& position, const Eigen::Quaterniond& orientation);

  // Whether the MAV's collision sphere touches any world geom at its current
  // pose; `where` receives a contact point.
  bool in_collision(Eigen::Vector3d* where = nullptr) const;

  // Distance along the unit `direction` to the nearest world geom, ignoring
  // the MAV's own; nothing when the ray hits nothing.
  std::optional<double> ray(const Eigen::Vector3d& origin, const Eigen::Vector3d& direction) const;

 private:
  // Finds the vehicle in the loaded model and makes the world's geoms its
  // obstacles; throws for worlds it cannot fly in.
  void take_vehicle(const std::string& mjcf_path);

  mjModel* model_ = nullptr;
  mjData* data_ = nullptr;
  int camera_id_ = -1;
  int vehicle_body_ = -1;
  int vehicle_geom_ = -1;
  int qpos_address_ = -1;
};

// Makes MuJoCo report errors by throwing instead of waiting on stdin.
void install_mujoco_error_handler();

}  // namespace ipp::sim
