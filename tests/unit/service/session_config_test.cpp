#include "service/session_config.h"

#include <gtest/gtest.h>

#include "service/presets.h"
#include "service/request_error.h"

namespace ipp::service {
namespace {

grpc::StatusCode code_of(const std::string& preset, const std::string& yaml,
                         const ipp::v1::SessionConfig& overrides, std::string* message) {
  try {
    resolve_session_config(preset, yaml, overrides);
  } catch (const RequestError& e) {
    *message = e.what();
    return e.code();
  }
  return grpc::StatusCode::OK;
}

TEST(SessionConfig, ShipsTheThreePresets) {
  const auto names = preset_names();
  for (const char* name : {"reconstruction", "exploration", "rh-nbvp"}) {
    EXPECT_NE(std::find(names.begin(), names.end(), name), names.end()) << name;
  }
}

TEST(SessionConfig, DefaultPresetIsTheReconstructionPlanner) {
  const auto config = resolve_session_config("", "", {});
  EXPECT_EQ(config.planner().gain(), ipp::v1::GAIN_KIND_RECONSTRUCTION);
  EXPECT_EQ(config.planner().value(), ipp::v1::VALUE_KIND_GLOBAL_NORMALIZATION);
  EXPECT_TRUE(config.planner().persistent_tree());
  EXPECT_DOUBLE_EQ(config.map().voxel_size_m(), 0.1);
  EXPECT_DOUBLE_EQ(config.map().distance_field_voxel_size_m(), 0.1);
}

TEST(SessionConfig, PresetsDifferWhereThePaperSays) {
  const auto exploration = resolve_session_config("exploration", "", {});
  EXPECT_EQ(exploration.planner().gain(), ipp::v1::GAIN_KIND_UNKNOWN_VOLUME);
  EXPECT_EQ(exploration.planner().value(), ipp::v1::VALUE_KIND_GLOBAL_NORMALIZATION);
  EXPECT_TRUE(exploration.planner().persistent_tree());

  const auto baseline = resolve_session_config("rh-nbvp", "", {});
  EXPECT_EQ(baseline.planner().gain(), ipp::v1::GAIN_KIND_UNKNOWN_VOLUME);
  EXPECT_EQ(baseline.planner().value(), ipp::v1::VALUE_KIND_EXPONENTIAL);
  EXPECT_FALSE(baseline.planner().persistent_tree());
  EXPECT_FALSE(baseline.planner().local_sampling());
  EXPECT_FALSE(baseline.planner().rewiring());
  EXPECT_DOUBLE_EQ(baseline.planner().exponential_lambda(), 0.5);
}

TEST(SessionConfig, EveryFieldIsSetAfterResolution) {
  const auto config = resolve_session_config("exploration", "", {});
  for (const google::protobuf::Message* part :
       {static_cast<const google::protobuf::Message*>(&config.map()),
        static_cast<const google::protobuf::Message*>(&config.planner())}) {
    const auto* descriptor = part->GetDescriptor();
    for (int i = 0; i < descriptor->field_count(); ++i) {
      EXPECT_TRUE(part->GetReflection()->HasField(*part, descriptor->field(i)))
          << descriptor->field(i)->name();
    }
  }
}

TEST(SessionConfig, YamlThenFieldsOverrideThePreset) {
  ipp::v1::SessionConfig overrides;
  overrides.mutable_planner()->set_update_radius_m(4.5);
  const auto config = resolve_session_config(
      "rh-nbvp", "planner: {update_radius_m: 2.0, yaw_sections: 6}\nmap: {voxel_size_m: 0.05}",
      overrides);
  EXPECT_DOUBLE_EQ(config.planner().update_radius_m(), 4.5);
  EXPECT_EQ(config.planner().yaw_sections(), 6u);
  EXPECT_DOUBLE_EQ(config.map().voxel_size_m(), 0.05);
  EXPECT_FALSE(config.planner().persistent_tree());
}

TEST(SessionConfig, ErrorsNameTheRequestFieldThatCarriedThem) {
  std::string message;
  EXPECT_EQ(code_of("greedy", "", {}, &message), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_NE(message.find("preset: unknown preset 'greedy'"), std::string::npos);

  EXPECT_EQ(code_of("", "planner: {max_edge_length_m: -1}", {}, &message),
            grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_NE(message.find("config_yaml.planner.max_edge_length_m"), std::string::npos);

  ipp::v1::SessionConfig overrides;
  overrides.mutable_map()->set_truncation_voxels(0);
  EXPECT_EQ(code_of("", "", overrides, &message), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_NE(message.find("config.map.truncation_voxels"), std::string::npos);
}

}  // namespace
}  // namespace ipp::service
