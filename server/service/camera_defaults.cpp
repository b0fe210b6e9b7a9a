#include "camera_defaults.h"

namespace ipp::service {

ipp::v1::Pose forward_camera_mount() {
  // Columns of R_body_camera are the camera axes in the body frame:
  // x_c = -y_b, y_c = -z_b, z_c = x_b; as a quaternion (0.5, -0.5, 0.5, -0.5).
  ipp::v1::Pose pose;
  pose.mutable_position_m();
  auto* q = pose.mutable_orientation();
  q->set_w(0.5);
  q->set_x(-0.5);
  q->set_y(0.5);
  q->set_z(-0.5);
  return pose;
}

ipp::v1::CameraModel default_camera() {
  ipp::v1::CameraModel camera;
  auto* intrinsics = camera.mutable_intrinsics();
  intrinsics->set_width_px(640);
  intrinsics->set_height_px(480);
  // tan(45 deg) = 1 and tan(73.7 / 2 deg) ~ 0.749 give fx = 320 and fy = 320.
  intrinsics->set_fx_px(320.0);
  intrinsics->set_fy_px(320.0);
  intrinsics->set_cx_px(320.0);
  intrinsics->set_cy_px(240.0);
  *camera.mutable_body_to_camera() = forward_camera_mount();
  camera.set_min_range_m(0.1);
  camera.set_max_range_m(5.0);
  return camera;
}

ipp::v1::CameraModel complete_camera(const ipp::v1::CameraModel* camera) {
  if (camera == nullptr) return default_camera();
  ipp::v1::CameraModel complete = *camera;
  if (!complete.has_body_to_camera()) *complete.mutable_body_to_camera() = forward_camera_mount();
  return complete;
}

}  // namespace ipp::service
