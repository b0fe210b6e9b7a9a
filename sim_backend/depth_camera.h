#pragma once

#include <GL/osmesa.h>
#include <mujoco/mujoco.h>

#include <vector>

#include "mujoco_world.h"

namespace ipp::sim {

struct DepthImageSpec {
  int width = 640;
  int height = 480;
  double max_range_m = 5.0;
};

// Renders the MAV camera's depth offscreen with OSMesa (no display, no GPU)
// and turns MuJoCo's depth buffer into planar depth in metres, rows from the
// top; pixels seeing nothing within max range are +inf.
class DepthCamera {
 public:
  DepthCamera(const MujocoWorld& world, const DepthImageSpec& spec);
  ~DepthCamera();
  DepthCamera(const DepthCamera&) = delete;
  DepthCamera& operator=(const DepthCamera&) = delete;

  std::vector<float> render();

  // Pinhole intrinsics matching the render (square pixels, centred).
  double focal_length_px() const;
  const DepthImageSpec& spec() const { return spec_; }

 private:
  const MujocoWorld& world_;
  DepthImageSpec spec_;
  std::vector<unsigned char> colour_;
  OSMesaContext context_ = nullptr;
  mjvScene scene_;
  mjvCamera camera_;
  mjvOption options_;
  mjrContext render_context_;
  std::vector<float> buffer_;
};

}  // namespace ipp::sim
