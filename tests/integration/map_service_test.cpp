// Frames streamed into a real server; the map read back through every RPC.
#include <grpcpp/create_channel.h>
#include <gtest/gtest.h>
#include <octomap/OcTree.h>
#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <future>
#include <optional>
#include <sstream>
#include <thread>
#include <utility>

#include "file_download.h"
#include "integration/child_process.h"
#include "integration/loopback_server.h"
#include "integration/raw_call.h"
#include "integration/sensor_frames.h"
#include "integration/server_process.h"
#include "interruption.h"
#include "ipp/v1/planner_service.grpc.pb.h"
#include "planner_calls.h"
#include "service/planner_server.h"
#include "support/analytic_scene.h"
#include "support/temp_file.h"

namespace ipp::testing {
namespace {

using grpc::StatusCode;

class MapServiceTest : public ::testing::Test {
 protected:
  void SetUp() override {
    service::ServerConfig config;
    config.limits.max_query_points = 1000;
    config.limits.file_chunk_bytes = 64 * 1024;  // several chunks per file
    loopback_ = std::make_unique<LoopbackServer>(config);
    stub_ = loopback_->stub.get();

    ipp::v1::CreateSessionRequest request;
    request.set_vehicle_id("map-test");
    *request.mutable_bounds() = make_box(-6, -6, -1, 6, 6, 4);
    *request.mutable_camera() = camera_model(test_camera());
    grpc::ClientContext context;
    ipp::v1::Session session;
    ASSERT_TRUE(stub_->CreateSession(&context, request, &session).ok());
    session_id_ = session.session_id();
  }

  // Streams the room's views; returns the acks.
  std::vector<ipp::v1::FrameAck> stream(const std::vector<ipp::v1::SensorFrame>& frames) {
    grpc::ClientContext context;
    auto call = stub_->StreamFrames(&context);
    std::vector<ipp::v1::FrameAck> acks;
    for (const auto& frame : frames) {
      EXPECT_TRUE(call->Write(frame));
      ipp::v1::FrameAck ack;
      EXPECT_TRUE(call->Read(&ack));
      acks.push_back(ack);
    }
    call->WritesDone();
    EXPECT_TRUE(call->Finish().ok());
    return acks;
  }

  std::vector<ipp::v1::SensorFrame> room_frames(int count, uint64_t first_sequence = 1) {
    std::vector<ipp::v1::SensorFrame> frames;
    uint64_t sequence = first_sequence;
    for (const auto& pose : room_viewpoints(count)) {
      frames.push_back(sensor_frame(session_id_, sequence++, scene_.render(test_camera(), pose)));
    }
    return frames;
  }

  ipp::v1::SessionStats stats() {
    grpc::ClientContext context;
    ipp::v1::GetStatsRequest request;
    request.set_session_id(session_id_);
    ipp::v1::SessionStats response;
    EXPECT_TRUE(stub_->GetStats(&context, request, &response).ok());
    return response;
  }

  grpc::Status integrate(const ipp::v1::SensorFrame& frame, ipp::v1::FrameAck* ack) {
    grpc::ClientContext context;
    return stub_->IntegrateFrame(&context, frame, ack);
  }

  std::string download(bool mesh, ipp::v1::OccupancyFormat format = {}) {
    grpc::ClientContext context;
    std::unique_ptr<grpc::ClientReader<ipp::v1::FileChunk>> reader;
    if (mesh) {
      ipp::v1::GetMeshRequest request;
      request.set_session_id(session_id_);
      reader = stub_->GetMesh(&context, request);
    } else {
      ipp::v1::GetOccupancyMapRequest request;
      request.set_session_id(session_id_);
      request.set_format(format);
      reader = stub_->GetOccupancyMap(&context, request);
    }
    std::string file;
    ipp::v1::FileChunk chunk;
    while (reader->Read(&chunk)) {
      EXPECT_EQ(chunk.offset(), file.size());
      file += chunk.data();
      EXPECT_LE(file.size(), chunk.total_bytes());
    }
    EXPECT_TRUE(reader->Finish().ok());
    return file;
  }

  AnalyticScene scene_ = room_scene();
  std::unique_ptr<LoopbackServer> loopback_;
  ipp::v1::PlannerService::Stub* stub_ = nullptr;
  std::string session_id_;
};

TEST_F(MapServiceTest, StreamedFramesAreAckedInOrderAndDuplicatesIgnored) {
  const auto frames = room_frames(12);
  const auto acks = stream(frames);
  ASSERT_EQ(acks.size(), frames.size());
  for (std::size_t i = 0; i < acks.size(); ++i) {
    EXPECT_EQ(acks[i].sequence_number(), frames[i].sequence_number());
    EXPECT_EQ(acks[i].outcome(), ipp::v1::FRAME_OUTCOME_INTEGRATED) << acks[i].message();
  }
  const auto before = stats();
  EXPECT_EQ(before.frames_integrated(), 12u);

  // The same frames again, as a client retrying over a flaky link would.
  for (const auto& ack : stream({frames[3], frames[7]})) {
    EXPECT_EQ(ack.outcome(), ipp::v1::FRAME_OUTCOME_DUPLICATE);
  }
  const auto after = stats();
  EXPECT_EQ(after.frames_integrated(), 12u);
  EXPECT_EQ(after.frames_duplicate(), 2u);
  EXPECT_EQ(after.map_blocks(), before.map_blocks());
  EXPECT_EQ(after.counters().at("sequence_intervals"), 1u);
}

TEST_F(MapServiceTest, BadFramesInAStreamAreRejectedOneByOne) {
  auto frames = room_frames(3);
  frames[1].mutable_depth()->mutable_data()->resize(10);
  const auto acks = stream(frames);
  EXPECT_EQ(acks[0].outcome(), ipp::v1::FRAME_OUTCOME_INTEGRATED);
  EXPECT_EQ(acks[1].outcome(), ipp::v1::FRAME_OUTCOME_REJECTED);
  EXPECT_EQ(acks[1].message().rfind("depth.data", 0), 0u) << acks[1].message();
  EXPECT_EQ(acks[1].code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_EQ(acks[0].code(), 0) << "an integrated frame has no code";
  EXPECT_EQ(acks[2].outcome(), ipp::v1::FRAME_OUTCOME_INTEGRATED);
  EXPECT_EQ(stats().frames_rejected(), 1u);
}

TEST_F(MapServiceTest, AStreamEndsAtAFrameThatCannotBeParsedKeepingTheFramesBefore) {
  const auto frames = room_frames(3);
  std::string unparsable = frames[1].SerializeAsString();
  // A byte of the session id made a lone continuation byte.
  unparsable[unparsable.find(session_id_)] = '\x80';
  const auto result =
      raw_call(*loopback_->channel, "/ipp.v1.PlannerService/StreamFrames",
               {frames[0].SerializeAsString(), unparsable, frames[2].SerializeAsString()});
  EXPECT_EQ(result.status.error_code(), StatusCode::INVALID_ARGUMENT);
  EXPECT_EQ(result.status.error_message(), "frame 2 of the stream: session_id: not valid UTF-8");
  ASSERT_EQ(result.replies.size(), 1u);
  ipp::v1::FrameAck ack;
  ASSERT_TRUE(ack.ParseFromString(result.replies[0]));
  EXPECT_EQ(ack.outcome(), ipp::v1::FRAME_OUTCOME_INTEGRATED);
  EXPECT_EQ(stats().frames_integrated(), 1u);
  // The session takes the rest in a stream of their own.
  const auto acks = stream({frames[1], frames[2]});
  EXPECT_EQ(acks[0].outcome(), ipp::v1::FRAME_OUTCOME_INTEGRATED);
  EXPECT_EQ(acks[1].outcome(), ipp::v1::FRAME_OUTCOME_INTEGRATED);
  EXPECT_EQ(stats().frames_integrated(), 3u);
}

TEST_F(MapServiceTest, FramesStreamedAfterTheirSessionWasDeletedAreRejected) {
  const auto frames = room_frames(2);
  grpc::ClientContext context;
  auto call = stub_->StreamFrames(&context);
  ipp::v1::FrameAck ack;
  ASSERT_TRUE(call->Write(frames[0]) && call->Read(&ack));
  EXPECT_EQ(ack.outcome(), ipp::v1::FRAME_OUTCOME_INTEGRATED);
  {
    grpc::ClientContext delete_context;
    ipp::v1::DeleteSessionRequest request;
    request.set_session_id(session_id_);
    ipp::v1::DeleteSessionResponse response;
    ASSERT_TRUE(stub_->DeleteSession(&delete_context, request, &response).ok());
  }
  ASSERT_TRUE(call->Write(frames[1]) && call->Read(&ack));
  EXPECT_EQ(ack.outcome(), ipp::v1::FRAME_OUTCOME_REJECTED);
  EXPECT_EQ(ack.message(), "session_id: no session '" + session_id_ + "'");
  EXPECT_EQ(ack.code(), grpc::StatusCode::NOT_FOUND) << "not the frame's fault";
  call->WritesDone();
  EXPECT_TRUE(call->Finish().ok());
}

TEST_F(MapServiceTest, SessionsAndFramesStayWithinTheOctomapsReach) {
  // 32767 voxels of 0.1 m, less the camera's 5 m and the truncation's 0.3 m,
  // stretched to the corners of its view.
  const auto create = [&](double x0, ipp::v1::Session* session,
                          const ipp::v1::CameraModel& camera = camera_model(test_camera())) {
    ipp::v1::CreateSessionRequest request;
    request.set_vehicle_id("far-" + std::to_string(static_cast<int>(x0)));
    *request.mutable_bounds() = make_box(x0, 0, 0, x0 + 10, 10, 3);
    *request.mutable_camera() = camera;
    grpc::ClientContext context;
    return stub_->CreateSession(&context, request, session);
  };
  ipp::v1::Session refused;
  const auto beyond = create(3260, &refused);
  EXPECT_EQ(beyond.error_code(), StatusCode::INVALID_ARGUMENT);
  EXPECT_EQ(
      beyond.error_message(),
      "bounds: must lie within 3268.2172 m of the origin along each axis: the session's OctoMap "
      "reaches 32767 voxels of 0.1 m, less the camera's rays and mount");
  // Rays longer than the OctoMap reaches from its centre: no bounds would do.
  auto far_sighted = camera_model(test_camera());
  far_sighted.set_max_range_m(3000);
  const auto too_far = create(0, &refused, far_sighted);
  EXPECT_EQ(too_far.error_code(), StatusCode::INVALID_ARGUMENT);
  EXPECT_EQ(too_far.error_message().rfind("camera: casts rays beyond the OctoMap from anywhere", 0),
            0u)
      << too_far.error_message();
  ipp::v1::Session session;
  ASSERT_TRUE(create(3250, &session).ok());
  auto frame = room_frames(1)[0];
  frame.set_session_id(session.session_id());
  frame.mutable_body_pose()->mutable_position_m()->set_x(3255);
  ipp::v1::FrameAck ack;
  EXPECT_TRUE(integrate(frame, &ack).ok());
  frame.set_sequence_number(2);
  frame.mutable_body_pose()->mutable_position_m()->set_x(3270);
  const auto far = integrate(frame, &ack);
  EXPECT_EQ(far.error_code(), StatusCode::INVALID_ARGUMENT);
  EXPECT_EQ(far.error_message().rfind("body_pose.position_m: lies beyond 3268.2172 m", 0), 0u)
      << far.error_message();
  // Invalid is invalid, even under a number integrated already.
  frame.set_sequence_number(1);
  EXPECT_EQ(integrate(frame, &ack).error_code(), StatusCode::INVALID_ARGUMENT);
}

TEST_F(MapServiceTest, InvalidFramesAreRejectedAndLeaveTheMapUnchanged) {
  ipp::v1::FrameAck ack;
  ASSERT_TRUE(integrate(room_frames(1)[0], &ack).ok());
  const auto before = stats();
  const auto valid = room_frames(2, 10)[1];
  struct Case {
    std::string field;
    StatusCode code;
    std::function<void(ipp::v1::SensorFrame&)> mutate;
  };
  const std::vector<Case> cases = {
      {"session_id", StatusCode::INVALID_ARGUMENT, [](auto& f) { f.clear_session_id(); }},
      {"session_id", StatusCode::NOT_FOUND, [](auto& f) { f.set_session_id("s-nobody"); }},
      {"sequence_number", StatusCode::INVALID_ARGUMENT, [](auto& f) { f.clear_sequence_number(); }},
      {"timestamp_s", StatusCode::INVALID_ARGUMENT, [](auto& f) { f.set_timestamp_s(NAN); }},
      {"timestamp_s", StatusCode::INVALID_ARGUMENT, [](auto& f) { f.set_timestamp_s(-1); }},
      {"body_pose", StatusCode::INVALID_ARGUMENT, [](auto& f) { f.clear_body_pose(); }},
      {"body_pose.orientation", StatusCode::INVALID_ARGUMENT,
       [](auto& f) { f.mutable_body_pose()->mutable_orientation()->set_w(3); }},
      {"body_pose.position_m.x", StatusCode::INVALID_ARGUMENT,
       [](auto& f) { f.mutable_body_pose()->mutable_position_m()->set_x(INFINITY); }},
      {"depth", StatusCode::INVALID_ARGUMENT, [](auto& f) { f.clear_depth(); }},
      {"depth.encoding", StatusCode::INVALID_ARGUMENT,
       [](auto& f) { f.mutable_depth()->set_encoding(ipp::v1::DEPTH_ENCODING_UNSPECIFIED); }},
      {"depth.width_px", StatusCode::INVALID_ARGUMENT,
       [](auto& f) { f.mutable_depth()->set_width_px(100); }},
      {"depth.data", StatusCode::INVALID_ARGUMENT,
       [](auto& f) { f.mutable_depth()->mutable_data()->pop_back(); }},
      {"depth.data", StatusCode::INVALID_ARGUMENT,
       [](auto& f) { f.mutable_depth()->set_encoding(ipp::v1::DEPTH_ENCODING_UINT16_MM); }},
      {"intrinsics.fx_px", StatusCode::INVALID_ARGUMENT,
       [](auto& f) {
         *f.mutable_intrinsics() = camera_model(test_camera()).intrinsics();
         f.mutable_intrinsics()->set_fx_px(0);
       }},
      {"depth.height_px", StatusCode::INVALID_ARGUMENT,
       [](auto& f) { *f.mutable_intrinsics() = camera_model(test_camera(160, 100)).intrinsics(); }},
      {"body_pose.position_m", StatusCode::INVALID_ARGUMENT,
       [](auto& f) { f.mutable_body_pose()->mutable_position_m()->set_z(-2e9); }},
      // Beyond the OctoMap's reach, which no frame of the session passes,
      // and beyond the server's max_map_extent_m too: malformed first.
      {"body_pose.position_m: lies beyond", StatusCode::INVALID_ARGUMENT,
       [](auto& f) { f.mutable_body_pose()->mutable_position_m()->set_z(-9e5); }},
      {"body_pose.position_m: lies more than max_map_extent_m", StatusCode::RESOURCE_EXHAUSTED,
       [](auto& f) { f.mutable_body_pose()->mutable_position_m()->set_z(-1500); }},
      // More pixels than the limit, and a depth image of another size.
      {"depth.width_px", StatusCode::INVALID_ARGUMENT,
       [](auto& f) {
         *f.mutable_intrinsics() = camera_model(test_camera()).intrinsics();
         f.mutable_intrinsics()->set_width_px(100'000);
         f.mutable_intrinsics()->set_height_px(100'000);
       }},
      // A view so wide that the box around it holds ~1e7 blocks.
      {"intrinsics: the frame's view spans", StatusCode::RESOURCE_EXHAUSTED,
       [](auto& f) {
         *f.mutable_intrinsics() = camera_model(test_camera()).intrinsics();
         f.mutable_intrinsics()->set_fx_px(5);
         f.mutable_intrinsics()->set_fy_px(5);
       }},
      // So wide that its rays leave the OctoMap from anywhere in the bounds.
      {"intrinsics: a view this wide", StatusCode::INVALID_ARGUMENT,
       [](auto& f) {
         *f.mutable_intrinsics() = camera_model(test_camera()).intrinsics();
         f.mutable_intrinsics()->set_fx_px(1e-6);
         f.mutable_intrinsics()->set_fy_px(1e-6);
       }},
  };
  for (const auto& c : cases) {
    auto frame = valid;
    c.mutate(frame);
    const auto status = integrate(frame, &ack);
    EXPECT_EQ(status.error_code(), c.code) << c.field << ": " << status.error_message();
    EXPECT_EQ(status.error_message().rfind(c.field, 0), 0u) << status.error_message();
  }
  const auto after = stats();
  EXPECT_EQ(after.frames_integrated(), before.frames_integrated());
  EXPECT_EQ(after.map_blocks(), before.map_blocks());
  EXPECT_EQ(after.map_bytes(), before.map_bytes());
  // The valid frame still goes in afterwards: its sequence number was not
  // burnt by the rejected attempts.
  ASSERT_TRUE(integrate(valid, &ack).ok());
  EXPECT_EQ(ack.outcome(), ipp::v1::FRAME_OUTCOME_INTEGRATED);
}

// A session of `server` for a vehicle with this camera, mapping the box
// (-x, -y, -1) to (x, y, 4).
std::string limited_session(LoopbackServer& server, const std::string& vehicle, double x, double y,
                            const map::PinholeCamera& camera, const std::string& config_yaml = "") {
  ipp::v1::CreateSessionRequest request;
  request.set_vehicle_id(vehicle);
  request.set_config_yaml(config_yaml);
  *request.mutable_bounds() = make_box(-x, -y, -1, x, y, 4);
  *request.mutable_camera() = camera_model(camera);
  grpc::ClientContext context;
  ipp::v1::Session session;
  EXPECT_TRUE(server.stub->CreateSession(&context, request, &session).ok());
  return session.session_id();
}

ipp::v1::SessionStats stats_of(LoopbackServer& server, const std::string& session_id) {
  grpc::ClientContext context;
  ipp::v1::GetStatsRequest request;
  request.set_session_id(session_id);
  ipp::v1::SessionStats response;
  EXPECT_TRUE(server.stub->GetStats(&context, request, &response).ok());
  return response;
}

// Integrates the room seen from `viewpoints` poses, one frame at a time.
void map_room(LoopbackServer& server, const std::string& session_id, int viewpoints) {
  const auto scene = room_scene();
  uint64_t sequence = 1;
  for (const auto& pose : room_viewpoints(viewpoints)) {
    grpc::ClientContext context;
    ipp::v1::FrameAck ack;
    EXPECT_TRUE(server.stub
                    ->IntegrateFrame(
                        &context,
                        sensor_frame(session_id, sequence++, scene.render(test_camera(), pose)),
                        &ack)
                    .ok());
  }
}

TEST(MapServiceLimits, FramesThatWouldGrowTheMapPastItsLimitAreRefused) {
  service::ServerConfig config;
  config.limits.max_map_blocks = 150;
  LoopbackServer server(config);
  const std::string session_id = limited_session(server, "small-map", 6, 6, test_camera());
  const auto stats = [&] { return stats_of(server, session_id); };
  const auto scene = room_scene();
  uint64_t sequence = 1;
  int refused = 0;
  std::vector<ipp::v1::SensorFrame> integrated;
  for (const auto& pose : room_viewpoints(12)) {
    const auto before = stats();
    grpc::ClientContext context;
    ipp::v1::FrameAck ack;
    auto frame = sensor_frame(session_id, sequence++, scene.render(test_camera(), pose));
    const auto status = server.stub->IntegrateFrame(&context, frame, &ack);
    const auto after = stats();
    EXPECT_LE(after.map_blocks(), 150u);
    if (status.ok()) {
      integrated.push_back(std::move(frame));
      continue;
    }
    ++refused;
    EXPECT_EQ(status.error_code(), StatusCode::RESOURCE_EXHAUSTED);
    EXPECT_EQ(status.error_message().rfind("depth: the frame could add up to", 0), 0u)
        << status.error_message();
    EXPECT_EQ(after.map_blocks(), before.map_blocks());
    EXPECT_EQ(after.frames_integrated(), before.frames_integrated());
    EXPECT_EQ(after.frames_rejected(), before.frames_rejected() + 1);
  }
  EXPECT_GT(refused, 0);
  EXPECT_LT(refused, 12);
  // Sent again, as after a link loss: duplicates, however full the map.
  for (const auto& frame : integrated) {
    grpc::ClientContext context;
    ipp::v1::FrameAck ack;
    const auto status = server.stub->IntegrateFrame(&context, frame, &ack);
    EXPECT_TRUE(status.ok()) << frame.sequence_number() << ": " << status.error_message();
    EXPECT_EQ(ack.outcome(), ipp::v1::FRAME_OUTCOME_DUPLICATE);
  }
}

// A 40 x 40 m session on a server whose maps, and distance fields, hold 60
// blocks, with a small camera of the given range.
struct SixtyBlockSession {
  static service::ServerConfig config() {
    service::ServerConfig config;
    config.limits.max_map_blocks = 60;
    return config;
  }
  SixtyBlockSession(const std::string& vehicle, double range_m) : server(config()) {
    camera.max_range_m = range_m;
    session_id = limited_session(server, vehicle, 40, 40, camera);
  }
  uint64_t field_blocks() {
    return stats_of(server, session_id).counters().at("distance_field_blocks");
  }

  LoopbackServer server;
  map::PinholeCamera camera = test_camera(40, 30);
  std::string session_id;
};

TEST(MapServiceLimits, FramesThatMeasureNothingCannotGrowTheDistanceFieldPastTheLimit) {
  // Each frame still clears the space around the body; moved on frame by
  // frame, that alone would allocate distance-field blocks without end. A
  // short range: the TSDF's own check counts the blocks a frame's view
  // spans, whatever it measured.
  SixtyBlockSession limited("blind", 1.0);
  auto& [server, camera, session_id] = limited;
  const auto field_blocks = [&] {
    return std::pair(limited.field_blocks(), stats_of(server, session_id).frames_integrated());
  };
  const AnalyticScene nothing;
  int refused = 0;
  for (int i = 0; i < 36; ++i) {
    const Eigen::Vector3d body(-35.0 + 2.0 * i, 0.0, 1.5);
    map::DepthFrame frame = nothing.render(camera, look_at(body, body + Eigen::Vector3d::UnitX()));
    std::fill(frame.depth_m.begin(), frame.depth_m.end(), 0.0f);  // no return at all
    const auto before = field_blocks();
    grpc::ClientContext context;
    ipp::v1::FrameAck ack;
    const auto status = server.stub->IntegrateFrame(
        &context, sensor_frame(session_id, static_cast<uint64_t>(i + 1), frame), &ack);
    const auto after = field_blocks();
    EXPECT_LE(after.first, 60u);
    if (status.ok()) continue;
    ++refused;
    EXPECT_EQ(status.error_code(), StatusCode::RESOURCE_EXHAUSTED);
    EXPECT_EQ(status.error_message().rfind(
                  "body_pose.position_m: clearing the space around the vehicle could add", 0),
              0u)
        << status.error_message();
    EXPECT_EQ(after, before);
  }
  EXPECT_GT(refused, 0);
  EXPECT_LT(refused, 36);
}

TEST_F(MapServiceTest, QueryMapClassifiesAndInterpolates) {
  stream(room_frames(12));
  ipp::v1::QueryMapRequest request;
  request.set_session_id(session_id_);
  const std::vector<Eigen::Vector3d> points = {
      {0.0, 0.0, 2.0}, {0.0, 0.0, -0.05}, {9.0, 9.0, 1.0}, {1.6, 1.5, 1.3}, {1e300, 0.0, 0.0}};
  for (const auto& p : points) {
    auto* point = request.add_points_m();
    point->set_x(p.x());
    point->set_y(p.y());
    point->set_z(p.z());
  }
  grpc::ClientContext context;
  ipp::v1::QueryMapResponse response;
  ASSERT_TRUE(stub_->QueryMap(&context, request, &response).ok());
  ASSERT_EQ(response.samples_size(), 5);
  EXPECT_EQ(response.samples(0).state(), ipp::v1::VOXEL_STATE_FREE);
  EXPECT_EQ(response.samples(1).state(), ipp::v1::VOXEL_STATE_OCCUPIED);
  EXPECT_EQ(response.samples(2).state(), ipp::v1::VOXEL_STATE_UNKNOWN);
  EXPECT_TRUE(response.samples(3).interpolated());
  EXPECT_LT(std::abs(response.samples(3).distance_m()), 0.05) << "on top of the box";
  EXPECT_GT(response.samples(0).weight(), 0.0);
  EXPECT_EQ(response.samples(4).state(), ipp::v1::VOXEL_STATE_UNKNOWN) << "far beyond the map";
}

TEST_F(MapServiceTest, QueryMapLimitsAndValidation) {
  ipp::v1::QueryMapRequest request;
  request.set_session_id(session_id_);
  for (int i = 0; i < 1001; ++i) request.add_points_m();
  grpc::ClientContext context;
  ipp::v1::QueryMapResponse response;
  EXPECT_EQ(stub_->QueryMap(&context, request, &response).error_code(),
            StatusCode::RESOURCE_EXHAUSTED);
  request.clear_points_m();
  request.add_points_m()->set_y(NAN);
  grpc::ClientContext again;
  const auto status = stub_->QueryMap(&again, request, &response);
  EXPECT_EQ(status.error_code(), StatusCode::INVALID_ARGUMENT);
  EXPECT_EQ(status.error_message(), "points_m[0].y: must be finite");
  // Form before limits: a point that is not finite among too many.
  for (int i = 0; i < 1000; ++i) request.add_points_m();
  grpc::ClientContext both;
  const auto first = stub_->QueryMap(&both, request, &response);
  EXPECT_EQ(first.error_code(), StatusCode::INVALID_ARGUMENT);
  EXPECT_EQ(first.error_message(), "points_m[0].y: must be finite");
}

TEST(MapServiceLimits, ADistanceFieldGrownPastTheLimitByTheMapStillTakesFramesThatClearNothingNew) {
  // The field's blocks grow with the TSDF's (which has a limit of its own)
  // as well as by clearing: past the limit that way, a frame clearing no new
  // block is no reason to refuse.
  SixtyBlockSession limited("full-field", 3.0);
  auto& [server, camera, session_id] = limited;
  const auto field_blocks = [&] { return limited.field_blocks(); };
  testing::AnalyticScene wall;
  wall.add(make_box({-40, 2.5, -1}, {40, 2.7, 4}));
  uint64_t sequence = 1;
  const auto send = [&](const Eigen::Vector3d& body, bool measured) {
    map::DepthFrame frame = wall.render(camera, look_at(body, body + Eigen::Vector3d::UnitY()));
    if (!measured) std::fill(frame.depth_m.begin(), frame.depth_m.end(), 0.0f);
    grpc::ClientContext context;
    ipp::v1::FrameAck ack;
    return server.stub->IntegrateFrame(&context, sensor_frame(session_id, sequence++, frame), &ack);
  };
  // Clearing alone, along the wall, until the field is full.
  Eigen::Vector3d last_cleared;
  for (int i = 0; i < 36; ++i) {
    const Eigen::Vector3d body(-35.0 + 2.0 * i, 0.0, 1.5);
    if (!send(body, false).ok()) break;
    last_cleared = body;
  }
  ASSERT_LE(field_blocks(), 60u);
  // Where it cleared already: the wall's blocks join the field.
  ASSERT_TRUE(send(last_cleared, true).ok());
  ASSERT_GT(field_blocks(), 60u) << "the premise: the map took the field past the limit";
  const auto again = send(last_cleared, true);
  EXPECT_TRUE(again.ok()) << again.error_message();
  EXPECT_EQ(send(last_cleared + Eigen::Vector3d(10, 0, 0), false).error_code(),
            StatusCode::RESOURCE_EXHAUSTED)
      << "clearing new blocks is still refused";
}

// A server holding one export at a time, in small chunks, with a session of
// the room mapped from twelve viewpoints; and a stub that reads slowly: a
// small flow-control window that does not grow keeps the server's export
// writing, and holding its file, until the client has read nearly all of it.
struct OneExportAtATime {
  explicit OneExportAtATime(double stall_s = 60.0) : server(config(stall_s)) {
    session_id = limited_session(server, "exports", 6, 6, test_camera());
    map_room(server, session_id, 12);
    grpc::ChannelArguments slow;
    slow.SetInt(GRPC_ARG_HTTP2_STREAM_LOOKAHEAD_BYTES, 16 * 1024);
    slow.SetInt(GRPC_ARG_HTTP2_BDP_PROBE, 0);
    slow_stub = ipp::v1::PlannerService::NewStub(grpc::CreateCustomChannel(
        server.server->address(), grpc::InsecureChannelCredentials(), slow));
  }
  static service::ServerConfig config(double stall_s) {
    service::ServerConfig config;
    config.limits.max_concurrent_exports = 1;
    config.limits.file_chunk_bytes = 4096;
    config.limits.export_stall_s = stall_s;
    return config;
  }
  // The CLI's download of the mesh, which waits for a slot as it waits out
  // an outage; the bytes it wrote.
  std::size_t download_mesh() const {
    client::ClientOptions options;
    options.server = server.server->address();
    options.reconnect_s = 20.0;
    const TempFile file("ipp-export-" + std::to_string(::getpid()) + ".ply");
    return client::PlannerCalls(options).download_mesh(session_id, file.path(),
                                                       client::OnSignal::kCancel);
  }

  // A mesh export over the channel of small windows.
  std::unique_ptr<grpc::ClientReader<ipp::v1::FileChunk>> slow_mesh(
      grpc::ClientContext& context) const {
    ipp::v1::GetMeshRequest mesh;
    mesh.set_session_id(session_id);
    return slow_stub->GetMesh(&context, mesh);
  }

  LoopbackServer server;
  std::string session_id;
  std::unique_ptr<ipp::v1::PlannerService::Stub> slow_stub;
};

TEST(MapServiceLimits, ExportsBeyondTheLimitAreRefusedWhileOneIsStreaming) {
  const OneExportAtATime exports;
  const auto& [server, session_id, slow_stub] = exports;
  grpc::ClientContext streaming;
  auto reader = exports.slow_mesh(streaming);
  ipp::v1::FileChunk chunk;
  ASSERT_TRUE(reader->Read(&chunk));
  ASSERT_GT(chunk.total_bytes(), 50u * 16 * 1024) << "the mesh spans many windows";
  const auto refused = [&] {
    grpc::ClientContext context;
    ipp::v1::GetOccupancyMapRequest request;
    request.set_session_id(session_id);
    request.set_format(ipp::v1::OCCUPANCY_FORMAT_OCTOMAP_BT);
    auto other = server.stub->GetOccupancyMap(&context, request);
    ipp::v1::FileChunk first;
    while (other->Read(&first)) {
    }
    return other->Finish();
  };
  const auto status = refused();
  EXPECT_EQ(status.error_code(), StatusCode::UNAVAILABLE);
  EXPECT_EQ(status.error_message(),
            "GetOccupancyMap: exports under way already reach limits.max_concurrent_exports (1); "
            "retry once one has ended");
  // The CLI's download waits for the slot.
  auto waiting = std::async(std::launch::async, [&] { return exports.download_mesh(); });
  EXPECT_EQ(waiting.wait_for(std::chrono::milliseconds(500)), std::future_status::timeout)
      << "the download went through while the slot was held";
  std::size_t received = chunk.data().size();
  while (reader->Read(&chunk)) received += chunk.data().size();
  EXPECT_TRUE(reader->Finish().ok());
  EXPECT_EQ(received, chunk.total_bytes());
  EXPECT_EQ(waiting.get(), chunk.total_bytes());
  EXPECT_TRUE(refused().ok()) << "the slot is free once the streams have ended";
}

TEST(MapServiceLimits, AnExportWhoseClientStopsReadingIsCancelledAndFreesItsSlot) {
  const OneExportAtATime exports(/*stall_s=*/0.3);
  grpc::ClientContext streaming;
  auto reader = exports.slow_mesh(streaming);
  ipp::v1::FileChunk chunk;
  ASSERT_TRUE(reader->Read(&chunk));
  // Reading no more: the export is cancelled, and the next one goes through.
  EXPECT_EQ(exports.download_mesh(), chunk.total_bytes());
  std::size_t received = chunk.data().size();
  while (reader->Read(&chunk)) received += chunk.data().size();
  EXPECT_LT(received, chunk.total_bytes());
  EXPECT_EQ(reader->Finish().error_code(), StatusCode::CANCELLED);
}

// An export, read to its end; the status it ends with. `patience`, when
// given, is the call's deadline from now.
using Patience = std::optional<std::chrono::steady_clock::duration>;
template <typename Request>
grpc::Status read_export(ipp::v1::PlannerService::Stub& stub,
                         std::unique_ptr<grpc::ClientReader<ipp::v1::FileChunk>> (
                             ipp::v1::PlannerService::Stub::*rpc)(grpc::ClientContext*,
                                                                  const Request&),
                         const std::string& session_id, Patience patience) {
  grpc::ClientContext context;
  if (patience) context.set_deadline(std::chrono::system_clock::now() + *patience);
  Request request;
  request.set_session_id(session_id);
  auto reader = (stub.*rpc)(&context, request);
  ipp::v1::FileChunk chunk;
  while (reader->Read(&chunk)) {
  }
  return reader->Finish();
}

// A server holding one export at a time, with a session of the room mapped
// at 0.05 m and no OctoMap layer of its own, whose OctoMap is converted from
// the TSDF when asked for (in about a second on this machine), and a session
// with an empty map, whose exports are made at once.
struct LargeExports {
  explicit LargeExports(service::ServerConfig config = {}) : server(one_export(config)) {
    large = limited_session(server, "large", 6, 6, test_camera(),
                            "map: {voxel_size_m: 0.05, octomap_enabled: false}");
    map_room(server, large, 24);
    empty = limited_session(server, "empty", 6, 6, test_camera());
  }
  static service::ServerConfig one_export(service::ServerConfig config) {
    config.limits.max_concurrent_exports = 1;
    return config;
  }
  grpc::Status octomap(const std::string& session_id, Patience patience = {}) const {
    return read_export(*server.stub, &ipp::v1::PlannerService::Stub::GetOccupancyMap, session_id,
                       patience);
  }
  grpc::Status mesh(const std::string& session_id, Patience patience = {}) const {
    return read_export(*server.stub, &ipp::v1::PlannerService::Stub::GetMesh, session_id, patience);
  }
  // The whole conversion of the large map, in this run on this machine.
  std::chrono::steady_clock::duration whole_octomap() const {
    const auto start = std::chrono::steady_clock::now();
    EXPECT_TRUE(octomap(large).ok());
    const auto whole = std::chrono::steady_clock::now() - start;
    EXPECT_GT(whole, std::chrono::milliseconds(100));
    return whole;
  }

  LoopbackServer server;
  std::string large;
  std::string empty;
};

// Ctrl-C while `ipp map octomap` waits for a large map's file: the command
// ends with status 1 and leaves neither the file nor a part of it, where
// the signal's default action left PATH.part.
TEST(MapServiceLimits, TheCliInterruptedDuringADownloadLeavesNoFile) {
  LargeExports exports;
  const auto whole = exports.whole_octomap();
  const TempFile file("ipp-cli-interrupted-" + std::to_string(::getpid()) + ".bt");
  const std::string part = file.path() + ".part";
  ChildProcess cli({kCli, "--server", exports.server.server->address(), "map", "octomap",
                    exports.large, "--out", file.path()});
  const auto give_up = std::chrono::steady_clock::now() + std::chrono::seconds(20);
  while (!std::filesystem::exists(part) && std::chrono::steady_clock::now() < give_up) {
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  ASSERT_TRUE(std::filesystem::exists(part)) << "the download never began";
  cli.send_signal(SIGINT);
  EXPECT_TRUE(cli.wait_for_stderr_line("interrupted by SIGINT", std::chrono::seconds(10)));
  EXPECT_EQ(cli.wait_for_exit(std::chrono::seconds(10)), 1);
  EXPECT_FALSE(std::filesystem::exists(file.path())) << "whole in " << whole.count() << " ns";
  EXPECT_FALSE(std::filesystem::exists(part));
}

// A client giving up on an export while the server still makes the file
// (a large map's takes seconds) stops the making: its slot is free again
// within a batch of blocks rather than once the file is done.
TEST(MapServiceLimits, AnExportItsClientGivesUpOnStopsWhileItsFileIsMade) {
  LargeExports exports;
  auto& server = exports.server;
  const std::string& large = exports.large;
  // How long the slot is held after a client gave up: until another export
  // (of the empty map) gets it.
  const auto slot_held_after = [&](const grpc::Status& given_up) {
    EXPECT_EQ(given_up.error_code(), StatusCode::DEADLINE_EXCEEDED);
    const auto since = std::chrono::steady_clock::now();
    grpc::Status next;
    while ((next = exports.octomap(exports.empty)).error_code() == StatusCode::UNAVAILABLE) {
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    EXPECT_TRUE(next.ok()) << next.error_message();
    return std::chrono::steady_clock::now() - since;
  };
  const auto mesh_updates = [&] {
    const ipp::v1::SessionStats stats = stats_of(server, large);
    for (const auto& timing : stats.timings()) {
      if (timing.stage() == "mesh_update") return timing.count();
    }
    return uint64_t{0};
  };

  const auto whole = exports.whole_octomap();
  EXPECT_LT(slot_held_after(exports.octomap(large, whole / 8)), whole / 2);

  // Meshing the whole map takes about as long; given up on, it stops with
  // its mesh unfinished (the blocks it did not reach stay to be meshed),
  // and the next export finishes it.
  EXPECT_LT(slot_held_after(exports.mesh(large, whole / 8)), whole / 2);
  EXPECT_EQ(mesh_updates(), 0u);
  ASSERT_TRUE(exports.mesh(large).ok());
  EXPECT_EQ(mesh_updates(), 1u);

  // A session deleted while its file is made stops the making too.
  auto exported = std::async(std::launch::async, [&] { return exports.octomap(large); });
  std::this_thread::sleep_for(whole / 8);
  const auto deleted = std::chrono::steady_clock::now();
  grpc::ClientContext deleting;
  ipp::v1::DeleteSessionRequest deletion;
  deletion.set_session_id(large);
  ipp::v1::DeleteSessionResponse nothing;
  ASSERT_TRUE(server.stub->DeleteSession(&deleting, deletion, &nothing).ok());
  const grpc::Status ended = exported.get();
  EXPECT_LT(std::chrono::steady_clock::now() - deleted, whole / 2);
  EXPECT_EQ(ended.error_code(), StatusCode::NOT_FOUND) << ended.error_message();
}

// A shutdown past its deadline cancels the calls left, and an export still
// making its file then stops within a batch of blocks: the server does not
// wait for the file (seconds on a large map) before it goes.
TEST(MapServiceLimits, AShutdownDoesNotWaitForAnExportToFinishItsFile) {
  service::ServerConfig config;
  config.shutdown_deadline_s = 0.05;
  LargeExports exports(config);
  const auto whole = exports.whole_octomap();
  auto exported = std::async(std::launch::async, [&] { return exports.octomap(exports.large); });
  std::this_thread::sleep_for(whole / 8);
  const auto shutting_down = std::chrono::steady_clock::now();
  exports.server.server->shutdown();
  EXPECT_LT(std::chrono::steady_clock::now() - shutting_down, whole / 2);
  EXPECT_FALSE(exported.get().ok());
}

// Reads as the CLI's download does, after a pause before the first piece.
struct LateReader {
  grpc::ClientReader<ipp::v1::FileChunk>& reader;
  std::chrono::milliseconds pause;
  bool Read(ipp::v1::FileChunk* chunk) {
    std::this_thread::sleep_for(std::exchange(pause, std::chrono::milliseconds(0)));
    return reader.Read(chunk);
  }
  grpc::Status Finish() { return reader.Finish(); }
};

TEST(MapServiceLimits, ADownloadTheServerCancelledForStallingSaysWhyAndLeavesNoFile) {
  const OneExportAtATime exports(/*stall_s=*/0.3);
  grpc::ClientContext streaming;
  auto reader = exports.slow_mesh(streaming);
  LateReader late{*reader, std::chrono::milliseconds(1500)};
  const auto path = (std::filesystem::temp_directory_path() /
                     ("ipp-stalled-" + std::to_string(::getpid()) + ".ply"))
                        .string();
  const client::CallInterruption uninterrupted(streaming, client::OnSignal::kFinish);
  proto::StallWatchdog patient([] {}, std::chrono::hours(1));
  try {
    client::save_stream(late, path, "GetMesh", uninterrupted, patient);
    FAIL() << "a download stalled past export_stall_s went through";
  } catch (const client::RpcError& error) {
    EXPECT_EQ(error.code(), StatusCode::CANCELLED);
    EXPECT_NE(std::string(error.what()).find("limits.export_stall_s"), std::string::npos)
        << error.what();
  }
  EXPECT_FALSE(std::filesystem::exists(path));
  EXPECT_FALSE(std::filesystem::exists(path + ".part"));
}

// Ctrl-C during `ipp map mesh`: the call is cancelled rather than the
// process killed, so the partial file is removed.
TEST(MapServiceLimits, AnInterruptedDownloadIsCancelledAndLeavesNoFile) {
  const OneExportAtATime exports;
  const client::InterruptionGuard guard;
  grpc::ClientContext streaming;
  const client::CallInterruption interruption(streaming, client::OnSignal::kCancel);
  auto reader = exports.slow_mesh(streaming);
  ipp::v1::FileChunk first;
  ASSERT_TRUE(reader->Read(&first));
  ASSERT_EQ(raise(SIGINT), 0);
  // The rest read only once the signal has been seen, as a large map's
  // would still be coming.
  const auto give_up = std::chrono::steady_clock::now() + std::chrono::seconds(10);
  while (interruption.cancelled_by() == nullptr && std::chrono::steady_clock::now() < give_up) {
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  const auto path = (std::filesystem::temp_directory_path() /
                     ("ipp-interrupted-" + std::to_string(::getpid()) + ".ply"))
                        .string();
  proto::StallWatchdog patient([] {}, std::chrono::hours(1));
  try {
    client::save_stream(*reader, path, "GetMesh", interruption, patient);
    FAIL() << "an interrupted download went through";
  } catch (const client::CommandError& error) {
    EXPECT_NE(std::string(error.what()).find("interrupted by SIGINT"), std::string::npos)
        << error.what();
  }
  EXPECT_STREQ(interruption.cancelled_by(), "SIGINT");
  EXPECT_FALSE(std::filesystem::exists(path));
  EXPECT_FALSE(std::filesystem::exists(path + ".part"));
}

TEST_F(MapServiceTest, MeshDownloadsAsAPlyNearTheSurfaces) {
  stream(room_frames(12));
  const std::string ply = download(true);
  const auto header_end = ply.find("end_header\n");
  ASSERT_NE(header_end, std::string::npos);
  std::istringstream header(ply.substr(0, header_end));
  std::string line;
  std::size_t vertices = 0;
  std::size_t faces = 0;
  while (std::getline(header, line)) {
    std::sscanf(line.c_str(), "element vertex %zu", &vertices);
    std::sscanf(line.c_str(), "element face %zu", &faces);
  }
  ASSERT_GT(vertices, 1000u);
  ASSERT_GT(faces, 1000u);
  const char* body = ply.data() + header_end + std::strlen("end_header\n");
  ASSERT_EQ(ply.size() - (body - ply.data()), vertices * 12 + faces * 13);
  std::size_t near = 0;
  for (std::size_t i = 0; i < vertices; ++i) {
    float xyz[3];
    std::memcpy(xyz, body + 12 * i, 12);
    near += scene_.surface_distance(Eigen::Vector3d(xyz[0], xyz[1], xyz[2])) <= 0.05;
  }
  EXPECT_GE(static_cast<double>(near) / vertices, 0.97);
}

TEST_F(MapServiceTest, OccupancyMapsDownloadInBothOctomapFormats) {
  stream(room_frames(6));
  std::istringstream bt(download(false, ipp::v1::OCCUPANCY_FORMAT_OCTOMAP_BT));
  octomap::OcTree tree(0.1);
  ASSERT_TRUE(tree.readBinary(bt));
  EXPECT_GT(tree.getNumLeafNodes(), 1000u);
  const auto* floor = tree.search(0.0, 0.0, -0.05);
  ASSERT_NE(floor, nullptr);
  EXPECT_TRUE(tree.isNodeOccupied(floor));
  const auto* air = tree.search(0.0, 0.0, 2.0);
  ASSERT_NE(air, nullptr);
  EXPECT_FALSE(tree.isNodeOccupied(air));

  std::istringstream ot(download(false, ipp::v1::OCCUPANCY_FORMAT_OCTOMAP_OT));
  std::unique_ptr<octomap::AbstractOcTree> full(octomap::AbstractOcTree::read(ot));
  ASSERT_NE(full, nullptr);
  EXPECT_EQ(full->getTreeType(), "OcTree");
}

TEST_F(MapServiceTest, StatsReportTheMapAndItsStageTimings) {
  stream(room_frames(4));
  const auto s = stats();
  EXPECT_EQ(s.frames_received(), 4u);
  EXPECT_GT(s.map_blocks(), 0u);
  EXPECT_EQ(s.map_voxels(), s.map_blocks() * 4096);
  EXPECT_GT(s.map_bytes(), 0u);
  std::set<std::string> stages;
  for (const auto& timing : s.timings()) {
    stages.insert(timing.stage());
    EXPECT_GT(timing.count(), 0u);
  }
  EXPECT_TRUE(stages.contains("tsdf_integration"));
  EXPECT_TRUE(stages.contains("distance_field_update"));
  EXPECT_TRUE(stages.contains("octomap_insertion"));
  grpc::ClientContext context;
  ipp::v1::GetSessionRequest request;
  request.set_session_id(session_id_);
  ipp::v1::Session session;
  ASSERT_TRUE(stub_->GetSession(&context, request, &session).ok());
  EXPECT_EQ(session.frames_integrated(), 4u);
}

// An export's status once its chunks are read.
template <typename Reader>
grpc::Status finished(Reader reader) {
  ipp::v1::FileChunk chunk;
  while (reader->Read(&chunk)) {
  }
  return reader->Finish();
}

TEST_F(MapServiceTest, UnknownSessionsAndFormatsAreRefused) {
  const auto expect_refused = [](const grpc::Status& status, StatusCode code,
                                 const std::string& field, const std::string& rpc) {
    EXPECT_EQ(status.error_code(), code) << rpc << ": " << status.error_message();
    EXPECT_EQ(status.error_message().rfind(field + ": ", 0), 0u)
        << rpc << ": " << status.error_message();
  };
  {
    grpc::ClientContext context;
    ipp::v1::GetOccupancyMapRequest request;
    request.set_session_id(session_id_);
    request.set_format(static_cast<ipp::v1::OccupancyFormat>(5));
    expect_refused(finished(stub_->GetOccupancyMap(&context, request)),
                   StatusCode::INVALID_ARGUMENT, "format", "GetOccupancyMap");
  }
  {
    grpc::ClientContext context;
    ipp::v1::GetMeshRequest request;
    request.set_session_id(session_id_);
    request.set_format(static_cast<ipp::v1::MeshFormat>(7));
    expect_refused(finished(stub_->GetMesh(&context, request)), StatusCode::INVALID_ARGUMENT,
                   "format", "GetMesh");
  }
  const std::string unknown = "s-unknown";
  {
    grpc::ClientContext context;
    ipp::v1::GetStatsRequest request;
    request.set_session_id(unknown);
    ipp::v1::SessionStats response;
    expect_refused(stub_->GetStats(&context, request, &response), StatusCode::NOT_FOUND,
                   "session_id", "GetStats");
  }
  {
    grpc::ClientContext context;
    ipp::v1::QueryMapRequest request;
    request.set_session_id(unknown);
    request.add_points_m();
    ipp::v1::QueryMapResponse response;
    expect_refused(stub_->QueryMap(&context, request, &response), StatusCode::NOT_FOUND,
                   "session_id", "QueryMap");
  }
  {
    grpc::ClientContext context;
    ipp::v1::GetMeshRequest request;
    request.set_session_id(unknown);
    expect_refused(finished(stub_->GetMesh(&context, request)), StatusCode::NOT_FOUND, "session_id",
                   "GetMesh");
  }
  {
    grpc::ClientContext context;
    ipp::v1::GetOccupancyMapRequest request;
    request.set_session_id(unknown);
    expect_refused(finished(stub_->GetOccupancyMap(&context, request)), StatusCode::NOT_FOUND,
                   "session_id", "GetOccupancyMap");
  }
}

// The bounds the server's limits are checked with: a frame with every field
// at its longest, and a chunk, each but for its data.
TEST(FrameMessages, AFrameAndAChunkTakeAtMostTheirBoundsBesideTheirData) {
  ipp::v1::SensorFrame frame;
  frame.set_session_id(std::string(128, 's'));
  frame.set_sequence_number(UINT64_MAX);
  frame.set_timestamp_s(1e9);
  auto* position = frame.mutable_body_pose()->mutable_position_m();
  position->set_x(-1e6);
  position->set_y(-1e6);
  position->set_z(-1e6);
  auto* q = frame.mutable_body_pose()->mutable_orientation();
  q->set_w(-0.5);
  q->set_x(-0.5);
  q->set_y(-0.5);
  q->set_z(-0.5);
  auto* intrinsics = frame.mutable_intrinsics();
  intrinsics->set_width_px(UINT32_MAX);
  intrinsics->set_height_px(UINT32_MAX);
  intrinsics->set_fx_px(1e9);
  intrinsics->set_fy_px(1e9);
  intrinsics->set_cx_px(1e9);
  intrinsics->set_cy_px(1e9);
  frame.mutable_depth()->set_width_px(UINT32_MAX);
  frame.mutable_depth()->set_height_px(UINT32_MAX);
  frame.mutable_depth()->set_encoding(ipp::v1::DEPTH_ENCODING_UINT16_MM);
  frame.mutable_depth()->set_data("d");
  // Less the byte of data; plus four bytes each for the lengths of the data
  // and of the image, which take five bytes rather than one when large.
  EXPECT_LE(frame.ByteSizeLong() - 1 + 8, service::kFrameEnvelopeBytes);

  ipp::v1::FileChunk chunk;
  chunk.set_data("d");
  chunk.set_offset(UINT64_MAX);
  chunk.set_total_bytes(UINT64_MAX);
  EXPECT_LE(chunk.ByteSizeLong() - 1 + 4, service::kFileChunkEnvelopeBytes);
}

}  // namespace
}  // namespace ipp::testing
