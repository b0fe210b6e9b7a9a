#include "service/config_conversion.h"

#include <gtest/gtest.h>

#include <cmath>

#include "service/request_error.h"

namespace ipp::service {
namespace {

TEST(ConfigConversion, EveryProtoFieldIsBound) {
  EXPECT_EQ(bound_map_config_fields(), ipp::v1::MapConfig::descriptor()->field_count());
  EXPECT_EQ(bound_planner_config_fields(), ipp::v1::PlannerConfig::descriptor()->field_count());
}

TEST(ConfigConversion, ToProtoSetsEveryFieldWithThePapersDefaults) {
  const auto planner = to_proto(planning::PlannerConfig{});
  const auto* descriptor = planner.GetDescriptor();
  for (int i = 0; i < descriptor->field_count(); ++i) {
    EXPECT_TRUE(planner.GetReflection()->HasField(planner, descriptor->field(i)))
        << descriptor->field(i)->name();
  }
  EXPECT_EQ(planner.gain(), ipp::v1::GAIN_KIND_RECONSTRUCTION);
  EXPECT_EQ(planner.local_sampling_count(), 10u);
  EXPECT_DOUBLE_EQ(planner.local_sampling_radius_m(), 1.5);
  EXPECT_DOUBLE_EQ(planner.update_radius_m(), 3.0);
  EXPECT_DOUBLE_EQ(planner.min_impact_factor(), 0.01);
  EXPECT_DOUBLE_EQ(planner.ray_subsampling_factor(), 3.0);
  EXPECT_DOUBLE_EQ(planner.collision_radius_m(), 1.2);
  EXPECT_DOUBLE_EQ(to_proto(map::MapConfig{}).voxel_size_m(), 0.10);
}

TEST(ConfigConversion, RoundTripsNonDefaultValues) {
  planning::PlannerConfig planner;
  planner.gain = planning::GainKind::kSurfaceFrontier;
  planner.value = planning::ValueKind::kLinear;
  planner.rewiring = false;
  planner.yaw_sections = 8;
  planner.linear_alpha = 1.25;
  const auto back = from_proto(to_proto(planner));
  EXPECT_EQ(back.gain, planning::GainKind::kSurfaceFrontier);
  EXPECT_EQ(back.value, planning::ValueKind::kLinear);
  EXPECT_FALSE(back.rewiring);
  EXPECT_EQ(back.yaw_sections, 8u);
  EXPECT_DOUBLE_EQ(back.linear_alpha, 1.25);

  map::MapConfig map;
  map.truncation_voxels = 5;
  map.voxel_size_m = 0.2;
  EXPECT_EQ(from_proto(to_proto(map)).truncation_voxels, 5);
  EXPECT_DOUBLE_EQ(from_proto(to_proto(map)).voxel_size_m, 0.2);
}

std::string planner_error(const ipp::v1::PlannerConfig& config) {
  try {
    validate_planner_config(config, "config.planner");
  } catch (const RequestError& e) {
    EXPECT_EQ(e.code(), grpc::StatusCode::INVALID_ARGUMENT);
    return e.what();
  }
  return {};
}

TEST(ConfigConversion, ValidationNamesTheOutOfRangeField) {
  ipp::v1::PlannerConfig config;
  config.set_max_edge_length_m(0.0);
  EXPECT_NE(
      planner_error(config).find("config.planner.max_edge_length_m: must be in [0.001, 1000]"),
      std::string::npos);
  // A value too small for six decimals is still told as it was given.
  config.set_max_edge_length_m(2e-7);
  EXPECT_NE(planner_error(config).find("must be in [0.001, 1000], got 2e-07"), std::string::npos)
      << planner_error(config);
  config = {};
  config.set_yaw_sections(0);
  EXPECT_NE(planner_error(config).find("config.planner.yaw_sections"), std::string::npos);
  config = {};
  config.set_linear_alpha(std::nan(""));
  EXPECT_NE(planner_error(config).find("must be finite"), std::string::npos);
  config = {};
  config.set_gain(ipp::v1::GAIN_KIND_UNSPECIFIED);
  EXPECT_NE(planner_error(config).find("config.planner.gain: must be one of the defined values"),
            std::string::npos);
  config = {};
  config.set_value(static_cast<ipp::v1::ValueKind>(42));
  EXPECT_NE(planner_error(config).find("got 42"), std::string::npos);
}

TEST(ConfigConversion, UnsetFieldsAreNotValidated) {
  EXPECT_EQ(planner_error(ipp::v1::PlannerConfig{}), "");
  EXPECT_EQ(planner_error(to_proto(planning::PlannerConfig{})), "");
  EXPECT_NO_THROW(validate_map_config(to_proto(map::MapConfig{}), "config.map"));
}

TEST(ConfigConversion, MapValidationNamesTheField) {
  ipp::v1::MapConfig config;
  config.set_voxel_size_m(-0.1);
  try {
    validate_map_config(config, "config.map");
    FAIL();
  } catch (const RequestError& e) {
    EXPECT_NE(std::string(e.what()).find("config.map.voxel_size_m"), std::string::npos);
  }
}

}  // namespace
}  // namespace ipp::service
