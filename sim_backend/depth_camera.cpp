#include "depth_camera.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>

namespace ipp::sim {

DepthCamera::DepthCamera(const MujocoWorld& world, const DepthImageSpec& spec)
    : world_(world), spec_(spec), colour_(static_cast<std::size_t>(spec.width) * spec.height * 4) {
  context_ = OSMesaCreateContextExt(OSMESA_RGBA, 24, 0, 0, nullptr);
  if (context_ == nullptr) throw std::runtime_error("OSMesa: cannot create a context");
  if (!OSMesaMakeCurrent(context_, colour_.data(), GL_UNSIGNED_BYTE, spec.width, spec.height)) {
    OSMesaDestroyContext(context_);
    throw std::runtime_error("OSMesa: cannot make the context current");
  }
  // MuJoCo sizes its offscreen buffer and clip planes from the model: set
  // them for this camera before making the render context.
  auto* model = const_cast<mjModel*>(world.model());
  model->vis.global.offwidth = std::max(model->vis.global.offwidth, spec.width);
  model->vis.global.offheight = std::max(model->vis.global.offheight, spec.height);
  // Clip planes are relative to the model extent. Near at 5 cm keeps close
  // objects, and nearer than the collision sphere reaches, every surface the
  // camera can come to (a surface clipped away would be seen through);
  // far beyond the range keeps depth precision where it matters.
  const double near_m = std::min(0.05, 0.5 * world.collision_radius_m());
  model->vis.map.znear = static_cast<float>(near_m / model->stat.extent);
  model->vis.map.zfar = static_cast<float>(4.0 * spec.max_range_m / model->stat.extent);
  model->vis.quality.shadowsize = 0;
  // Multisampling resolves depth from sub-pixel samples: each pixel must be
  // the depth through its centre.
  model->vis.quality.offsamples = 0;
  // Finer tessellation of curved geoms: the drawn sphere of radius 0.5 m
  // is then within a millimetre of the true one.
  model->vis.quality.numslices = std::max(model->vis.quality.numslices, 64);
  model->vis.quality.numstacks = std::max(model->vis.quality.numstacks, 64);
  mjv_defaultScene(&scene_);
  mjv_defaultCamera(&camera_);
  mjv_defaultOption(&options_);
  mjr_defaultContext(&render_context_);
  // MuJoCo's errors are exceptions here (install_mujoco_error_handler), and
  // a constructor that throws runs no destructor: what was made goes.
  try {
    // Room for every geom: MuJoCo leaves out of the picture those past it.
    mjv_makeScene(model, &scene_, model->ngeom + 100);
    mjr_makeContext(model, &render_context_, mjFONTSCALE_100);
    mjr_setBuffer(mjFB_OFFSCREEN, &render_context_);
  } catch (...) {
    mjr_freeContext(&render_context_);
    mjv_freeScene(&scene_);
    OSMesaDestroyContext(context_);
    throw;
  }
  // Every group of geoms (MuJoCo shows only 0-2 by default: the collision
  // geoms of many models are in 3) but the MAV's own sphere; no sites, which
  // are markers, not surfaces.
  for (int group = 0; group < mjNGROUP; ++group) {
    options_.geomgroup[group] = group != kVehicleGeomGroup;
    options_.sitegroup[group] = 0;
  }
  // Nor spatial tendons, which MuJoCo draws as capsules by default: they
  // neither collide nor are ground truth.
  options_.flags[mjVIS_TENDON] = 0;
  // Nor a skybox, a cylinder at 0.7 of the far clip that writes depth: a
  // camera wider than about 115 degrees would see it within its range.
  scene_.flags[mjRND_SKYBOX] = 0;
  camera_.type = mjCAMERA_FIXED;
  camera_.fixedcamid = world.camera_id();
  buffer_.resize(static_cast<std::size_t>(spec.width) * spec.height);
}

DepthCamera::~DepthCamera() {
  mjr_freeContext(&render_context_);
  mjv_freeScene(&scene_);
  if (context_) OSMesaDestroyContext(context_);
}

double DepthCamera::focal_length_px() const {
  const double fovy = world_.model()->cam_fovy[world_.camera_id()] * std::numbers::pi / 180.0;
  return spec_.height / 2.0 / std::tan(fovy / 2.0);
}

std::vector<float> DepthCamera::render() {
  if (!OSMesaMakeCurrent(context_, colour_.data(), GL_UNSIGNED_BYTE, spec_.width, spec_.height)) {
    throw std::runtime_error("OSMesa: cannot make the context current");
  }
  const mjModel* model = world_.model();
  mjv_updateScene(model, world_.data(), &options_, nullptr, &camera_, mjCAT_ALL, &scene_);
  const mjrRect viewport = {0, 0, spec_.width, spec_.height};
  mjr_render(viewport, &scene_, &render_context_);
  mjr_readPixels(nullptr, buffer_.data(), viewport, &render_context_);
  const double near = model->vis.map.znear * model->stat.extent;
  const double far = model->vis.map.zfar * model->stat.extent;
  std::vector<float> depth(buffer_.size());
  for (int v = 0; v < spec_.height; ++v) {
    // OpenGL rows run bottom-up.
    const float* row =
        buffer_.data() + static_cast<std::size_t>(spec_.height - 1 - v) * spec_.width;
    for (int u = 0; u < spec_.width; ++u) {
      const double d = row[u];
      const double z = near * far / (far - d * (far - near));
      depth[static_cast<std::size_t>(v) * spec_.width + u] =
          d >= 1.0 || z > spec_.max_range_m ? std::numeric_limits<float>::infinity()
                                            : static_cast<float>(z);
    }
  }
  return depth;
}

}  // namespace ipp::sim
