#include "integration/sensor_frames.h"

#include <cstring>

#include "service/camera_defaults.h"
#include "service/frame_conversion.h"

namespace ipp::testing {

ipp::v1::CameraModel camera_model(const map::PinholeCamera& camera) {
  ipp::v1::CameraModel model;
  auto* intrinsics = model.mutable_intrinsics();
  intrinsics->set_width_px(camera.width);
  intrinsics->set_height_px(camera.height);
  intrinsics->set_fx_px(camera.fx);
  intrinsics->set_fy_px(camera.fy);
  intrinsics->set_cx_px(camera.cx);
  intrinsics->set_cy_px(camera.cy);
  *model.mutable_body_to_camera() = service::forward_camera_mount();
  model.set_min_range_m(camera.min_range_m);
  model.set_max_range_m(camera.max_range_m);
  return model;
}

ipp::v1::SensorFrame sensor_frame(const std::string& session_id, uint64_t sequence_number,
                                  const map::DepthFrame& frame) {
  const Eigen::Isometry3d body_to_camera = service::to_isometry(service::forward_camera_mount());
  const Eigen::Isometry3d world_from_body = frame.world_from_camera * body_to_camera.inverse();
  ipp::v1::SensorFrame out;
  out.set_session_id(session_id);
  out.set_sequence_number(sequence_number);
  out.set_timestamp_s(0.1 * static_cast<double>(sequence_number));
  auto* position = out.mutable_body_pose()->mutable_position_m();
  position->set_x(world_from_body.translation().x());
  position->set_y(world_from_body.translation().y());
  position->set_z(world_from_body.translation().z());
  const Eigen::Quaterniond q(world_from_body.rotation());
  auto* orientation = out.mutable_body_pose()->mutable_orientation();
  orientation->set_w(q.w());
  orientation->set_x(q.x());
  orientation->set_y(q.y());
  orientation->set_z(q.z());
  auto* depth = out.mutable_depth();
  depth->set_width_px(frame.camera.width);
  depth->set_height_px(frame.camera.height);
  depth->set_encoding(ipp::v1::DEPTH_ENCODING_FLOAT32_M);
  std::string bytes(frame.depth_m.size() * sizeof(float), '\0');
  std::memcpy(bytes.data(), frame.depth_m.data(), bytes.size());
  depth->set_data(std::move(bytes));
  return out;
}

ipp::v1::Box make_box(double x0, double y0, double z0, double x1, double y1, double z1) {
  ipp::v1::Box box;
  box.mutable_min_m()->set_x(x0);
  box.mutable_min_m()->set_y(y0);
  box.mutable_min_m()->set_z(z0);
  box.mutable_max_m()->set_x(x1);
  box.mutable_max_m()->set_y(y1);
  box.mutable_max_m()->set_z(z1);
  return box;
}

}  // namespace ipp::testing
