#include "mujoco_world.h"

#include <cstring>
#include <fstream>
#include <memory>
#include <sstream>
#include <stdexcept>

namespace ipp::sim {
namespace {

constexpr const char* kVehicleBody = "ipp_mav";
constexpr const char* kCamera = "ipp_depth_camera";

std::string read_text(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error("cannot read world " + path);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

// The user's MJCF with a second <worldbody> holding the MAV: MuJoCo merges
// repeated sections, so the user's own stay untouched.
std::string with_vehicle(const std::string& mjcf, const VehicleSpec& vehicle) {
  const auto end = mjcf.rfind("</mujoco>");
  if (end == std::string::npos) throw std::runtime_error("world is not an MJCF file: no </mujoco>");
  std::ostringstream body;
  // euler="90 -90 0" turns MuJoCo's camera (looking along its -z, y up)
  // to look along the body's x axis with z up.
  body << "<worldbody><body name=\"" << kVehicleBody << "\" mocap=\"true\">"
       << "<camera name=\"" << kCamera << "\" euler=\"90 -90 0\" fovy=\""
       << vehicle.vertical_fov_deg << "\"/>"
       << "<site name=\"ipp_mav_collision\" type=\"sphere\" size=\"" << vehicle.collision_radius_m
       << "\" rgba=\"0 0 0 0\"/>"
       << "</body></worldbody>\n";
  return mjcf.substr(0, end) + body.str() + mjcf.substr(end);
}

}  // namespace

void install_mujoco_error_handler() {
  mju_user_error = [](const char* message) { throw std::runtime_error(message); };
}

MujocoWorld::MujocoWorld(const std::string& mjcf_path, const VehicleSpec& vehicle) {
  install_mujoco_error_handler();
  const std::string text = with_vehicle(read_text(mjcf_path), vehicle);
  // The amended file goes through MuJoCo's virtual file system under the
  // world's own path, so that relative asset paths resolve as for the file.
  // (mjVFS is megabytes of fixed arrays: not for the stack.)
  auto vfs = std::make_unique<mjVFS>();
  mj_defaultVFS(vfs.get());
  if (mj_makeEmptyFileVFS(vfs.get(), mjcf_path.c_str(), static_cast<int>(text.size())) != 0) {
    throw std::runtime_error("cannot stage world " + mjcf_path);
  }
  const int slot = mj_findFileVFS(vfs.get(), mjcf_path.c_str());
  std::memcpy(vfs->filedata[slot], text.data(), text.size());
  char error[1024] = "";
  model_ = mj_loadXML(mjcf_path.c_str(), vfs.get(), error, sizeof error);
  mj_deleteVFS(vfs.get());
  if (model_ == nullptr) throw std::runtime_error("cannot load world " + mjcf_path + ": " + error);
  data_ = mj_makeData(model_);
  camera_id_ = mj_name2id(model_, mjOBJ_CAMERA, kCamera);
  vehicle_body_ = mj_name2id(model_, mjOBJ_BODY, kVehicleBody);
  mocap_id_ = model_->body_mocapid[vehicle_body_];
  mj_forward(model_, data_);
}

MujocoWorld::~MujocoWorld() {
  if (data_) mj_deleteData(data_);
  if (model_) mj_deleteModel(model_);
}

void MujocoWorld::set_vehicle_pose(const Eigen::Vector3d& position,
                                   const Eigen::Quaterniond& orientation) {
  for (int i = 0; i < 3; ++i) data_->mocap_pos[3 * mocap_id_ + i] = position[i];
  data_->mocap_quat[4 * mocap_id_ + 0] = orientation.w();
  data_->mocap_quat[4 * mocap_id_ + 1] = orientation.x();
  data_->mocap_quat[4 * mocap_id_ + 2] = orientation.y();
  data_->mocap_quat[4 * mocap_id_ + 3] = orientation.z();
  mj_forward(model_, data_);
}

std::optional<double> MujocoWorld::ray(const Eigen::Vector3d& origin,
                                       const Eigen::Vector3d& direction) const {
  int geom = -1;
  // flg_static = 1: world-body geoms count; the MAV body is excluded.
  const mjtNum distance =
      mj_ray(model_, data_, origin.data(), direction.data(), nullptr, 1, vehicle_body_, &geom);
  if (geom < 0 || distance < 0) return std::nullopt;
  return distance;
}

}  // namespace ipp::sim
