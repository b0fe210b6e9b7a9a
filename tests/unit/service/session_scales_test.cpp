#include "service/session_scales.h"

#include <gtest/gtest.h>

#include <functional>

#include "service/camera_defaults.h"
#include "service/request_error.h"
#include "service/session_config.h"

namespace ipp::service {
namespace {

struct Session {
  ipp::v1::SessionConfig config = resolve_session_config("", "", {});
  ipp::v1::CameraModel camera = complete_camera(nullptr);
};

// The message of the error the session raises, or "" if it passes:
// RESOURCE_EXHAUSTED over a limit of the server's, INVALID_ARGUMENT
// otherwise.
std::string error_of(const Session& session, const ServerLimits& limits = {}) {
  try {
    validate_session_scales(session.config);
    require_session_scales_within(session.config, session.camera, limits);
  } catch (const RequestError& e) {
    const bool over_limit = std::string(e.what()).find("server limit") != std::string::npos;
    EXPECT_EQ(e.code(), over_limit ? grpc::StatusCode::RESOURCE_EXHAUSTED
                                   : grpc::StatusCode::INVALID_ARGUMENT)
        << e.what();
    return e.what();
  }
  return {};
}

TEST(SessionScales, ThePresetsPassWithTheDefaultCamera) {
  for (const char* preset : {"reconstruction", "exploration", "rh-nbvp"}) {
    Session session;
    session.config = resolve_session_config(preset, "", {});
    EXPECT_EQ(error_of(session), "") << preset;
  }
}

TEST(SessionScales, EachOutgrownScaleNamesTheFieldToChange) {
  struct Case {
    const char* field;
    std::function<void(Session&)> change;
  };
  const std::vector<Case> cases = {
      {"config.map.distance_field_voxel_size_m",
       [](Session& s) { s.config.mutable_map()->set_distance_field_voxel_size_m(1.7); }},
      {"config.map.max_weight",
       [](Session& s) {
         s.config.mutable_map()->set_max_weight(0.001);
         s.config.mutable_map()->set_unknown_weight_epsilon(0.01);
       }},
      {"config.planner.confidence_weight_threshold",
       [](Session& s) {
         s.config.mutable_planner()->set_gain(ipp::v1::GAIN_KIND_VOXEL_CONFIDENCE);
         s.config.mutable_map()->set_max_weight(0.3);
       }},
      {"config.planner.min_nodes_to_finish",
       [](Session& s) { s.config.mutable_planner()->set_min_nodes_to_finish(20'001); }},
      {"config.planner.collision_radius_m",
       [](Session& s) { s.config.mutable_planner()->set_collision_radius_m(12.3); }},
      {"config.planner.collision_radius_m",
       [](Session& s) {
         s.config.mutable_planner()->set_collision_radius_m(10.0);
         s.config.mutable_planner()->set_node_clearance_margin_m(2.5);
       }},
      {"config.planner.clearing_radius_m",
       [](Session& s) { s.config.mutable_planner()->set_clearing_radius_m(13.0); }},
      {"camera.max_range_m", [](Session& s) { s.camera.set_max_range_m(25.7); }},
      {"camera.max_range_m", [](Session& s) { s.config.mutable_map()->set_voxel_size_m(0.01); }},
      {"config.planner.collision_check_step_m",
       [](Session& s) {
         s.config.mutable_planner()->set_max_edge_length_m(200.0);
         s.config.mutable_planner()->set_collision_check_step_m(0.001);
       }},
      // A pinhole of no focal length: the view's box is beyond counting.
      {"camera.max_range_m", [](Session& s) { s.camera.mutable_intrinsics()->set_fx_px(1e-12); }},
      // 170 degrees across: a frame's view may reach 1.5e5 blocks.
      {"camera.max_range_m",
       [](Session& s) {
         s.camera.mutable_intrinsics()->set_fx_px(s.camera.intrinsics().cx_px() / 11.4);
       }},
      // 30 distance checks an edge, for each of a million samples.
      {"config.planner.sample_attempts",
       [](Session& s) { s.config.mutable_planner()->set_sample_attempts(1'000'000); }},
      // Within the server's tree limit, but with as many neighbours each.
      {"config.planner.max_tree_nodes",
       [](Session& s) {
         s.config.mutable_planner()->set_max_tree_nodes(100'000);
         s.config.mutable_planner()->set_max_parent_candidates(1'000);
       }},
      {"config.planner.trajectory_sample_period_s",
       [](Session& s) {
         s.config.mutable_planner()->set_max_velocity_mps(0.001);
         s.config.mutable_planner()->set_trajectory_sample_period_s(0.001);
       }},
  };
  for (const auto& c : cases) {
    Session session;
    c.change(session);
    const std::string message = error_of(session);
    EXPECT_EQ(message.rfind(std::string(c.field) + ": ", 0), 0u) << c.field << ": " << message;
  }
}

// Its threshold matters to its own gain only.
TEST(SessionScales, AConfidenceThresholdAboveTheWeightCapFailsOnlyTheConfidenceGain) {
  Session session;
  session.config.mutable_map()->set_max_weight(0.3);
  EXPECT_EQ(error_of(session), "");
  session.config.mutable_planner()->set_gain(ipp::v1::GAIN_KIND_VOXEL_CONFIDENCE);
  session.config.mutable_planner()->set_confidence_weight_threshold(0.3);
  EXPECT_EQ(error_of(session), "") << "a voxel at the cap is confident";
}

// A tree discarded at every step counts the nodes grown over the steps of
// looking around.
TEST(SessionScales, AFinishBeyondTheTreesSizeFailsOnlyAPersistentTree) {
  Session session;
  session.config.mutable_planner()->set_min_nodes_to_finish(
      session.config.planner().max_tree_nodes());
  EXPECT_EQ(error_of(session), "");
  session.config = resolve_session_config("rh-nbvp", "", {});
  session.config.mutable_planner()->set_min_nodes_to_finish(
      session.config.planner().max_tree_nodes() + 1);
  EXPECT_EQ(error_of(session), "");
}

// Over a limit in one field and beyond a fixed bound in another: the bound,
// which no retry passes, is what the client is told.
TEST(SessionScales, AFixedBoundIsToldBeforeALimit) {
  Session session;
  session.camera.set_max_range_m(30.0);  // 300 voxels, over the 256 of the limit
  session.config.mutable_planner()->set_max_edge_length_m(150.0);
  session.config.mutable_planner()->set_collision_check_step_m(0.001);
  const std::string error = error_of(session);
  EXPECT_EQ(error.rfind("config.planner.collision_check_step_m: must be at least", 0), 0u) << error;
}

TEST(SessionScales, TheLimitsMoveWithTheServerConfiguration) {
  Session session;
  session.camera.set_max_range_m(25.0);
  ServerLimits limits;
  limits.max_frame_blocks = 1u << 20;
  EXPECT_EQ(error_of(session, limits), "") << "250 voxels";
  limits.max_range_voxels = 100;
  EXPECT_EQ(error_of(session, limits),
            "camera.max_range_m: exceeds the server limit of 100 map voxels (10 m)");
  limits.max_trajectory_points = 10;
  session.camera.set_max_range_m(5.0);
  EXPECT_NE(error_of(session, limits).find("over the server limit of 10"), std::string::npos);
  limits = ServerLimits{};
  session.config.mutable_planner()->set_max_tree_nodes(100'001);
  EXPECT_EQ(error_of(session, limits),
            "config.planner.max_tree_nodes: exceeds the server limit of 100000 (max_tree_nodes)");
  limits.max_tree_nodes = 200'000;
  EXPECT_EQ(error_of(session, limits), "");
  session.config.mutable_planner()->set_best_path_rechecks(1'000'000);
  EXPECT_EQ(error_of(session, limits),
            "config.planner.best_path_rechecks: exceeds the server limit of 1000 "
            "(max_best_path_rechecks)");
}

TEST(SessionScales, TheDistanceFieldReachesTheCollisionRadius) {
  // The field keeps 127 voxels: 12.7 m at 0.1 m, less the 0.5 m reserve.
  Session session;
  session.config.mutable_planner()->set_collision_radius_m(12.2);
  EXPECT_EQ(error_of(session), "");
  const auto field = distance_config(session.config);
  EXPECT_DOUBLE_EQ(field.max_distance_m, 12.7);
  EXPECT_DOUBLE_EQ(field.voxel_size_m, 0.1);
}

}  // namespace
}  // namespace ipp::service
