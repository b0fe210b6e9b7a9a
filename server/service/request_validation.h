#pragma once

#include <google/protobuf/message.h>

#include <string>

#include "ipp/v1/session.pb.h"
#include "server_limits.h"

namespace ipp::service {

// Field checks shared by all RPCs. Each throws RequestError with the status
// of DESIGN.md §2 and a message naming `path`. The validate_ checks are of
// form (INVALID_ARGUMENT), the require_..._within checks of the server's
// limits (RESOURCE_EXHAUSTED): a request runs all of the first before any of
// the second, for a limit says that a retry may pass and a malformed
// request never will.

// Every double and float anywhere in `message` must be finite.
void validate_finite_numbers(const google::protobuf::Message& message, const std::string& path);

void validate_session_id(const std::string& id, const std::string& path);
// 1-128 printable ASCII characters: a vehicle or request id.
void validate_printable_name(const std::string& id, const std::string& path);
void validate_quaternion(const ipp::v1::Quaternion& q, const std::string& path);
void validate_pose(const ipp::v1::Pose& pose, const std::string& path);
void validate_box(const ipp::v1::Box& box, const std::string& path);
void require_extent_within(const ipp::v1::Box& box, double max_extent_m, const std::string& path);
void validate_intrinsics(const ipp::v1::CameraIntrinsics& intrinsics, const std::string& path);
void require_pixels_within(const ipp::v1::CameraIntrinsics& intrinsics, const ServerLimits& limits,
                           const std::string& path);
void validate_camera(const ipp::v1::CameraModel& camera, const std::string& path);
void require_camera_within(const ipp::v1::CameraModel& camera, const ServerLimits& limits,
                           const std::string& path);

// Whether `p` lies within `margin_m` of `box` along every axis: where
// coordinates stay far from overflowing the map's voxel indices.
bool within_reach(const ipp::v1::Vector3& p, const ipp::v1::Box& box, double margin_m);

// Checks the form of everything of a CreateSession request but the
// configuration, which resolve_session_config validates, and the size of
// config_yaml, which must come before it is parsed.
void validate_create_session(const ipp::v1::CreateSessionRequest& request,
                             const ServerLimits& limits);
// The rest of the request against the server's limits, once the
// configuration's form has been checked too.
void require_create_session_within(const ipp::v1::CreateSessionRequest& request,
                                   const ServerLimits& limits);

}  // namespace ipp::service
