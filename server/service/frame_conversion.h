#pragma once

#include "ipp/v1/sensing.pb.h"
#include "ipp/v1/session.pb.h"
#include "map/depth_frame.h"
#include "server_limits.h"

namespace ipp::service {

// Checks a frame against its session (camera, bounds, the OctoMap's reach),
// then against the server limits; throws RequestError (INVALID_ARGUMENT,
// then RESOURCE_EXHAUSTED) naming the field.
void validate_sensor_frame(const ipp::v1::SensorFrame& frame, const ipp::v1::Session& session,
                           const ServerLimits& limits);

// The map's camera of `intrinsics` with `camera`'s range.
map::PinholeCamera to_pinhole_camera(const ipp::v1::CameraIntrinsics& intrinsics,
                                     const ipp::v1::CameraModel& camera);

// A validated frame as the map takes it: depth decoded, camera pose in the
// world from the body pose and the mount.
map::DepthFrame to_depth_frame(const ipp::v1::SensorFrame& frame,
                               const ipp::v1::CameraModel& camera);

Eigen::Isometry3d to_isometry(const ipp::v1::Pose& pose);

// The frame's own intrinsics where it has them, else the camera's.
const ipp::v1::CameraIntrinsics& intrinsics_of(const ipp::v1::SensorFrame& frame,
                                               const ipp::v1::CameraModel& camera);

}  // namespace ipp::service
