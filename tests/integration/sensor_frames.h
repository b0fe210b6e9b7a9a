#pragma once

#include "ipp/v1/planner_service.grpc.pb.h"
#include "map/depth_frame.h"

namespace ipp::testing {

// The session camera matching `camera`, mounted looking along body x.
ipp::v1::CameraModel camera_model(const map::PinholeCamera& camera);

// A SensorFrame carrying `frame` (float32 metres) for a vehicle whose camera
// has the forward mount of camera_model().
ipp::v1::SensorFrame sensor_frame(const std::string& session_id, uint64_t sequence_number,
                                  const map::DepthFrame& frame);

ipp::v1::Box make_box(double x0, double y0, double z0, double x1, double y1, double z1);

}  // namespace ipp::testing
