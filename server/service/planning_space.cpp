#include "planning_space.h"

#include <cmath>

namespace ipp::service {
namespace {

Eigen::Vector3d to_vector(const ipp::v1::Vector3& v) {
  return {v.x(), v.y(), v.z()};
}

}  // namespace

planning::PlanningSpace planning_space(const ipp::v1::Session& session) {
  const auto& intrinsics = session.camera().intrinsics();
  const auto& planner = session.config().planner();
  planning::PlanningSpace space;
  space.bounds_min = to_vector(session.bounds().min_m());
  space.bounds_max = to_vector(session.bounds().max_m());
  space.view.target_min = to_vector(session.target().min_m());
  space.view.target_max = to_vector(session.target().max_m());
  space.view.range_m = session.camera().max_range_m();
  space.view.yaw_sections = static_cast<int>(planner.yaw_sections());
  space.view.subsampling = planner.ray_subsampling_factor();
  space.view.vertical_fov_rad = 2.0 * std::atan(intrinsics.height_px() / 2.0 / intrinsics.fy_px());
  space.horizontal_fov_rad = 2.0 * std::atan(intrinsics.width_px() / 2.0 / intrinsics.fx_px());
  return space;
}

}  // namespace ipp::service
