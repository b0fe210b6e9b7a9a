#pragma once

#include "ipp/v1/config.pb.h"
#include "map/map_config.h"
#include "planning/planner_config.h"

namespace ipp::service {

// Conversions between the libraries' configuration structs and their wire
// form. to_proto sets every field; from_proto expects every field set (a
// resolved configuration) and leaves unset ones at the struct's default.
ipp::v1::MapConfig to_proto(const map::MapConfig& config);
ipp::v1::PlannerConfig to_proto(const planning::PlannerConfig& config);
map::MapConfig from_proto(const ipp::v1::MapConfig& config);
planning::PlannerConfig from_proto(const ipp::v1::PlannerConfig& config);

// Throws RequestError(INVALID_ARGUMENT) naming `path` + the field when a
// value is out of its documented range or an enum is unspecified.
void validate_map_config(const ipp::v1::MapConfig& config, const std::string& path);
void validate_planner_config(const ipp::v1::PlannerConfig& config, const std::string& path);

// `v` in the fewest digits that read back as it (5, 0.005, 1e-07, 10000001).
std::string format_number(double v);

// Number of fields the conversions cover; tests compare it with the proto
// descriptors so that a new field cannot be forgotten.
int bound_map_config_fields();
int bound_planner_config_fields();

}  // namespace ipp::service
