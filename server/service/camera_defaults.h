#pragma once

#include "ipp/v1/geometry.pb.h"

namespace ipp::service {

// The paper's camera (90 x 73.7 degrees, 5 m) at 640 x 480, mounted looking
// along the body's x axis.
ipp::v1::CameraModel default_camera();

// Rotation from the camera optical frame (z forward, x right, y down) to a
// forward-looking body frame (x forward, y left, z up).
ipp::v1::Pose forward_camera_mount();

// `camera` with the mount filled in where unset; an unset camera gives
// default_camera().
ipp::v1::CameraModel complete_camera(const ipp::v1::CameraModel* camera);

}  // namespace ipp::service
