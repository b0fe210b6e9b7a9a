#pragma once

#include "ipp/v1/session.pb.h"
#include "planning/planner.h"

namespace ipp::service {

// What a session's planner may use and must reward: bounds, target region,
// and the camera's field of view and range.
planning::PlanningSpace planning_space(const ipp::v1::Session& session);

}  // namespace ipp::service
