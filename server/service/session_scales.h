#pragma once

#include "ipp/v1/session.pb.h"
#include "map/distance_field.h"
#include "server_limits.h"

namespace ipp::service {

// The distance field a session's configuration asks for.
map::DistanceFieldConfig distance_config(const ipp::v1::SessionConfig& config);

// Checks what a session's fields imply together, each valid on its own,
// against fixed bounds: the weight a voxel can reach against the one that
// counts as observed, the distance field's reach and coarsening, the work of
// one tree expansion and the tree's kept neighbourhoods. Throws RequestError
// (INVALID_ARGUMENT) naming the field to change.
void validate_session_scales(const ipp::v1::SessionConfig& config);
// Then against the server's limits: the camera's range in map voxels (which
// sizes the planner's view and each frame's rays) and the map blocks one
// frame may reach, the tree's nodes, the best-path rechecks and the points of
// one trajectory segment. Throws RequestError (RESOURCE_EXHAUSTED).
void require_session_scales_within(const ipp::v1::SessionConfig& config,
                                   const ipp::v1::CameraModel& camera, const ServerLimits& limits);

// How far from the origin along each axis a session's vehicle may take a
// frame with `intrinsics`: its rays then stay within the reach of the
// OctoMap the session keeps or exports.
double frame_reach_m(const ipp::v1::Session& description,
                     const ipp::v1::CameraIntrinsics& intrinsics);
// Throws RequestError (INVALID_ARGUMENT) naming `camera` when its rays and
// mount alone pass the OctoMap's reach, else `bounds` when they reach beyond
// frame_reach_m.
void validate_frame_reach(const ipp::v1::Session& description);

}  // namespace ipp::service
