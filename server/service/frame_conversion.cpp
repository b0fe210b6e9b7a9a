#include "frame_conversion.h"

#include <algorithm>
#include <cmath>

#include "config_conversion.h"
#include "request_error.h"
#include "request_validation.h"
#include "session_scales.h"

namespace ipp::service {
namespace {

map::DepthEncoding to_encoding(ipp::v1::DepthEncoding encoding) {
  return encoding == ipp::v1::DEPTH_ENCODING_UINT16_MM ? map::DepthEncoding::kUint16Millimetres
                                                       : map::DepthEncoding::kFloat32Metres;
}

}  // namespace

const ipp::v1::CameraIntrinsics& intrinsics_of(const ipp::v1::SensorFrame& frame,
                                               const ipp::v1::CameraModel& camera) {
  return frame.has_intrinsics() ? frame.intrinsics() : camera.intrinsics();
}

Eigen::Isometry3d to_isometry(const ipp::v1::Pose& pose) {
  const auto& q = pose.orientation();
  Eigen::Isometry3d out = Eigen::Isometry3d::Identity();
  out.linear() = Eigen::Quaterniond(q.w(), q.x(), q.y(), q.z()).normalized().toRotationMatrix();
  out.translation() =
      Eigen::Vector3d(pose.position_m().x(), pose.position_m().y(), pose.position_m().z());
  return out;
}

void validate_sensor_frame(const ipp::v1::SensorFrame& frame, const ipp::v1::Session& session,
                           const ServerLimits& limits) {
  const ipp::v1::CameraModel& camera = session.camera();
  // 0 is what a client that never sets it sends: every frame after its
  // first would be a duplicate.
  require_field(frame.sequence_number() > 0, "sequence_number", "must be set (numbers start at 1)");
  require_field(std::isfinite(frame.timestamp_s()), "timestamp_s", "must be finite");
  require_field(frame.timestamp_s() >= 0.0, "timestamp_s", "must be >= 0");
  require_field(frame.has_body_pose(), "body_pose", "required");
  validate_pose(frame.body_pose(), "body_pose");
  if (frame.has_intrinsics()) validate_intrinsics(frame.intrinsics(), "intrinsics");
  require_field(frame.has_depth(), "depth", "required");
  const auto& depth = frame.depth();
  require_field(depth.encoding() == ipp::v1::DEPTH_ENCODING_FLOAT32_M ||
                    depth.encoding() == ipp::v1::DEPTH_ENCODING_UINT16_MM,
                "depth.encoding", "must be DEPTH_ENCODING_FLOAT32_M or DEPTH_ENCODING_UINT16_MM");
  const auto& intrinsics = intrinsics_of(frame, camera);
  require_field(depth.width_px() == intrinsics.width_px(), "depth.width_px",
                "is " + std::to_string(depth.width_px()) + " but the camera is " +
                    std::to_string(intrinsics.width_px()) + " px wide");
  require_field(depth.height_px() == intrinsics.height_px(), "depth.height_px",
                "is " + std::to_string(depth.height_px()) + " but the camera is " +
                    std::to_string(intrinsics.height_px()) + " px high");
  const uint64_t expected = static_cast<uint64_t>(depth.width_px()) * depth.height_px() *
                            map::bytes_per_pixel(to_encoding(depth.encoding()));
  require_field(depth.data().size() == expected, "depth.data",
                "holds " + std::to_string(depth.data().size()) + " bytes, expected " +
                    std::to_string(expected) + " (width_px * height_px * bytes per pixel)");
  // Rays beyond the OctoMap's reach: malformed, not over a limit, for no
  // retry of the frame from there integrates. The session's camera reaches
  // past its bounds (checked at its creation); a frame's own may not reach
  // out from anywhere.
  const double reach = frame_reach_m(session, intrinsics);
  require_field(reach > 0.0, "intrinsics",
                "a view this wide casts rays beyond the session's OctoMap from anywhere");
  const auto& position = frame.body_pose().position_m();
  require_field(
      std::max({std::abs(position.x()), std::abs(position.y()), std::abs(position.z())}) <= reach,
      "body_pose.position_m",
      "lies beyond " + format_number(reach) +
          " m of the origin along an axis, where the session's OctoMap ends for its rays");
  if (frame.has_intrinsics()) require_pixels_within(frame.intrinsics(), limits, "intrinsics");
  require_within_limit(
      within_reach(frame.body_pose().position_m(), session.bounds(), limits.max_map_extent_m),
      "body_pose.position_m",
      "lies more than max_map_extent_m (" + format_number(limits.max_map_extent_m) +
          " m) outside the session's bounds");
}

map::PinholeCamera to_pinhole_camera(const ipp::v1::CameraIntrinsics& intrinsics,
                                     const ipp::v1::CameraModel& camera) {
  map::PinholeCamera out;
  out.width = static_cast<int>(intrinsics.width_px());
  out.height = static_cast<int>(intrinsics.height_px());
  out.fx = intrinsics.fx_px();
  out.fy = intrinsics.fy_px();
  out.cx = intrinsics.cx_px();
  out.cy = intrinsics.cy_px();
  out.min_range_m = camera.min_range_m();
  out.max_range_m = camera.max_range_m();
  return out;
}

map::DepthFrame to_depth_frame(const ipp::v1::SensorFrame& frame,
                               const ipp::v1::CameraModel& camera) {
  map::DepthFrame out;
  out.camera = to_pinhole_camera(intrinsics_of(frame, camera), camera);
  out.world_from_camera = to_isometry(frame.body_pose()) * to_isometry(camera.body_to_camera());
  out.depth_m = map::decode_depth(frame.depth().data(), to_encoding(frame.depth().encoding()),
                                  out.camera.width, out.camera.height);
  return out;
}

}  // namespace ipp::service
