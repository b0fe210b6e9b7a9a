#include "mujoco_world.h"

#include <algorithm>
#include <cstring>
#include <fstream>
#include <memory>
#include <sstream>
#include <stdexcept>
#include <string>

namespace ipp::sim {
namespace {

constexpr const char* kVehicleBody = "ipp_mav";
constexpr const char* kCamera = "ipp_depth_camera";
constexpr const char* kVehicleGeom = "ipp_mav_collision";
constexpr int kContactRoom = 100;
// MuJoCo draws geoms of lower alpha as transparent.
constexpr float kOpaqueAlpha = 0.995f;

// The alpha MuJoCo draws a geom with: its own colour's, unless that is the
// default and a material gives one.
float drawn_alpha(const mjModel& model, int geom) {
  const float* rgba = model.geom_rgba + 4 * geom;
  const bool default_colour =
      rgba[0] == 0.5f && rgba[1] == 0.5f && rgba[2] == 0.5f && rgba[3] == 1.0f;
  const int material = model.geom_matid[geom];
  return material >= 0 && default_colour ? model.mat_rgba[4 * material + 3] : rgba[3];
}

std::string read_text(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error("cannot read world " + path);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

// The user's MJCF with a second <worldbody> holding the MAV: MuJoCo merges
// repeated sections, so the user's own stay untouched.
std::string with_vehicle(const std::string& mjcf, const std::string& path,
                         const VehicleSpec& vehicle) {
  const auto end = mjcf.rfind("</mujoco>");
  if (end == std::string::npos) {
    throw std::runtime_error("world " + path + " is not an MJCF file: no </mujoco>");
  }
  std::ostringstream body;
  // xyaxes turns MuJoCo's camera (looking along its -z, y up) to look along
  // the body's x axis with z up; unlike euler angles, whatever the file's
  // <compiler angle eulerseq>.
  // Mass and inertia of its own, stated for the body (which
  // inertiafromgeom="false" wants) and for its geom (which "true" takes
  // instead, as a default density of 0 would leave it): otherwise a free
  // body MuJoCo refuses. (A file's inertiagrouprange that leaves out the
  // vehicle's group still does.)
  body << "<worldbody><body name=\"" << kVehicleBody << "\"><freejoint/>"
       << "<inertial pos=\"0 0 0\" mass=\"1\" diaginertia=\"0.01 0.01 0.01\"/>"
       << "<camera name=\"" << kCamera << "\" xyaxes=\"0 -1 0 0 0 1\" fovy=\""
       << vehicle.vertical_fov_deg << "\"/>"
       << "<geom name=\"" << kVehicleGeom << "\" type=\"sphere\" size=\""
       << vehicle.collision_radius_m << "\" group=\"" << kVehicleGeomGroup
       << "\" contype=\"1\" conaffinity=\"1\" mass=\"1\"/>"
       << "</body></worldbody>\n";
  return mjcf.substr(0, end) + body.str() + mjcf.substr(end);
}

}  // namespace

void install_mujoco_error_handler() {
  mju_user_error = [](const char* message) { throw std::runtime_error(message); };
}

MujocoWorld::MujocoWorld(const std::string& mjcf_path, const VehicleSpec& vehicle) {
  install_mujoco_error_handler();
  const std::string text = with_vehicle(read_text(mjcf_path), mjcf_path, vehicle);
  // The amended file goes through MuJoCo's virtual file system under the
  // world's own path, so that relative asset paths resolve as for the file.
  // (mjVFS is megabytes of fixed arrays: not for the stack.)
  auto vfs = std::make_unique<mjVFS>();
  mj_defaultVFS(vfs.get());
  if (mj_makeEmptyFileVFS(vfs.get(), mjcf_path.c_str(), static_cast<int>(text.size())) != 0) {
    throw std::runtime_error("cannot stage world " + mjcf_path +
                             " in MuJoCo's virtual file system (a path over " +
                             std::to_string(mjMAXVFSNAME) + " characters?)");
  }
  const int slot = mj_findFileVFS(vfs.get(), mjcf_path.c_str());
  std::memcpy(vfs->filedata[slot], text.data(), text.size());
  char error[1024] = "";
  model_ = mj_loadXML(mjcf_path.c_str(), vfs.get(), error, sizeof error);
  mj_deleteVFS(vfs.get());
  if (model_ == nullptr) throw std::runtime_error("cannot load world " + mjcf_path + ": " + error);
  // A constructor that throws runs no destructor.
  try {
    take_vehicle(mjcf_path);
    data_ = mj_makeData(model_);
    mj_forward(model_, data_);
  } catch (...) {
    if (data_) mj_deleteData(data_);
    mj_deleteModel(model_);
    throw;
  }
}

void MujocoWorld::take_vehicle(const std::string& mjcf_path) {
  camera_id_ = mj_name2id(model_, mjOBJ_CAMERA, kCamera);
  vehicle_body_ = mj_name2id(model_, mjOBJ_BODY, kVehicleBody);
  vehicle_geom_ = mj_name2id(model_, mjOBJ_GEOM, kVehicleGeom);
  if (camera_id_ < 0 || vehicle_body_ < 0 || vehicle_geom_ < 0) {
    throw std::runtime_error("world " + mjcf_path +
                             ": the vehicle added before its last </mujoco> did not load (is "
                             "that tag inside a comment?)");
  }
  // Geoms the camera would never see, yet obstacles (below).
  const auto refuse = [&](int g, const std::string& why) {
    const char* name = mj_id2name(model_, mjOBJ_GEOM, g);
    std::ostringstream message;
    message << "world " << mjcf_path << ": geom ";
    if (name != nullptr) {
      message << name;
    } else {
      message << '#' << g;
    }
    throw std::runtime_error(message.str() + why);
  };
  for (int g = 0; g < model_->ngeom; ++g) {
    if (g == vehicle_geom_) continue;
    // MuJoCo draws a group past 5 as group 5, hidden as well.
    if (model_->geom_group[g] >= kVehicleGeomGroup) {
      refuse(g, " is in group " + std::to_string(model_->geom_group[g]) +
                    ": the simulator keeps group " + std::to_string(kVehicleGeomGroup) +
                    " for the vehicle and hides it from its camera, as MuJoCo draws any group "
                    "past it; move it to groups 0-4");
    }
    // MuJoCo draws a transparent geom after the opaque ones, writing no
    // depth: the depth camera never sees it.
    if (const float alpha = drawn_alpha(*model_, g); alpha < kOpaqueAlpha) {
      std::ostringstream why;
      why << " is transparent (alpha " << alpha
          << "): MuJoCo draws it without depth, so the depth camera would never see it, and "
             "every geom is an obstacle; make it opaque or leave it out";
      refuse(g, why.str());
    }
  }
  // Every geom the camera sees is an obstacle, whatever its contact bits or
  // the file's options say: the world is never simulated, so they serve no
  // other purpose here. MuJoCo looks for no contact with the contact flag
  // or the whole constraint solver off, none with the vehicle with only the
  // file's predefined pairs, and keeps none without room for one.
  for (int g = 0; g < model_->ngeom; ++g) {
    if (g != vehicle_geom_) model_->geom_conaffinity[g] |= 1;
  }
  model_->opt.disableflags &= ~(mjDSBL_CONTACT | mjDSBL_CONSTRAINT);
  model_->opt.collision = mjCOL_ALL;
  // Any one of the vehicle's contacts is a collision; MuJoCo's default room,
  // so that a full list does not warn.
  model_->nconmax = std::max(model_->nconmax, kContactRoom);
  qpos_address_ = model_->jnt_qposadr[model_->body_jntadr[vehicle_body_]];
}

MujocoWorld::~MujocoWorld() {
  if (data_) mj_deleteData(data_);
  if (model_) mj_deleteModel(model_);
}

void MujocoWorld::set_vehicle_pose(const Eigen::Vector3d& position,
                                   const Eigen::Quaterniond& orientation) {
  mjtNum* qpos = data_->qpos + qpos_address_;
  for (int i = 0; i < 3; ++i) qpos[i] = position[i];
  qpos[3] = orientation.w();
  qpos[4] = orientation.x();
  qpos[5] = orientation.y();
  qpos[6] = orientation.z();
  // Kinematics and collision detection only: the vehicle is never stepped.
  mj_forward(model_, data_);
}

bool MujocoWorld::in_collision(Eigen::Vector3d* where) const {
  for (int i = 0; i < data_->ncon; ++i) {
    const mjContact& contact = data_->contact[i];
    if ((contact.geom1 == vehicle_geom_ || contact.geom2 == vehicle_geom_) && contact.dist <= 0) {
      if (where) *where = Eigen::Vector3d(contact.pos[0], contact.pos[1], contact.pos[2]);
      return true;
    }
  }
  return false;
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
