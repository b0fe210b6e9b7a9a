// The real server on a loopback port, driven through the generated stubs.
#include <grpcpp/create_channel.h>
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <functional>
#include <thread>
#include <vector>

#include "grpc/health/v1/health.grpc.pb.h"
#include "integration/loopback_server.h"
#include "ipp/v1/planner_service.grpc.pb.h"
#include "planner_calls.h"
#include "service/planner_server.h"
#include "service/request_error.h"

namespace ipp::service {
namespace {

using grpc::StatusCode;
using HealthStatus = grpc::health::v1::HealthCheckResponse;

class PlannerServiceTest : public ::testing::Test {
 protected:
  void SetUp() override {
    ServerConfig config;
    config.limits.max_sessions = 3;
    config.limits.max_message_bytes = 2 << 20;
    // Within it (check_limits_agree), and the default camera's frames too.
    config.limits.max_trajectory_points = 10'000;
    config.limits.max_image_pixels = 640 * 480;
    config.limits.file_chunk_bytes = 512 * 1024;
    config.limits.max_query_points = 50'000;
    config.limits.max_budget_cpu_ms = 1500.0;
    config.limits.max_budget_expansions = 4321;
    config.limits.max_tree_nodes = 20'000;  // the presets' trees
    // Above the overlong values echoed below.
    config.limits.max_config_yaml_bytes = 100'000;
    config.shutdown_deadline_s = 1.0;
    loopback_ = std::make_unique<testing::LoopbackServer>(config);
    server_ = loopback_->server.get();
    channel_ = loopback_->channel;
    stub_ = loopback_->stub.get();
  }

  static ipp::v1::CreateSessionRequest valid_request(const std::string& vehicle = "mav-1") {
    ipp::v1::CreateSessionRequest request;
    request.set_vehicle_id(vehicle);
    auto* bounds = request.mutable_bounds();
    bounds->mutable_min_m()->set_x(-10);
    bounds->mutable_min_m()->set_y(-10);
    bounds->mutable_max_m()->set_x(10);
    bounds->mutable_max_m()->set_y(10);
    bounds->mutable_max_m()->set_z(3);
    request.set_seed(7);
    return request;
  }

  grpc::Status create(const ipp::v1::CreateSessionRequest& request, ipp::v1::Session* out) {
    grpc::ClientContext context;
    return stub_->CreateSession(&context, request, out);
  }

  ipp::v1::ListSessionsResponse list() {
    grpc::ClientContext context;
    ipp::v1::ListSessionsResponse response;
    EXPECT_TRUE(stub_->ListSessions(&context, {}, &response).ok());
    return response;
  }

  HealthStatus::ServingStatus health(const std::string& service) {
    auto stub = grpc::health::v1::Health::NewStub(channel_);
    grpc::ClientContext context;
    grpc::health::v1::HealthCheckRequest request;
    request.set_service(service);
    HealthStatus response;
    EXPECT_TRUE(stub->Check(&context, request, &response).ok());
    return response.status();
  }

  // Asserts that CreateSession with `mutate`d request fails with `code` and
  // a message starting with `field`, and that no session appeared.
  void expect_create_rejected(const std::function<void(ipp::v1::CreateSessionRequest&)>& mutate,
                              StatusCode code, const std::string& field) {
    const auto before = list().SerializeAsString();
    auto request = valid_request();
    mutate(request);
    ipp::v1::Session session;
    const auto status = create(request, &session);
    EXPECT_EQ(status.error_code(), code) << status.error_message();
    EXPECT_EQ(status.error_message().rfind(field, 0), 0u)
        << "'" << status.error_message() << "' should start with '" << field << "'";
    EXPECT_EQ(list().SerializeAsString(), before) << "a rejected request changed the sessions";
  }

  std::unique_ptr<testing::LoopbackServer> loopback_;
  PlannerServer* server_ = nullptr;
  std::shared_ptr<grpc::Channel> channel_;
  ipp::v1::PlannerService::Stub* stub_ = nullptr;
};

TEST_F(PlannerServiceTest, CreateGetListDelete) {
  ipp::v1::Session created;
  ASSERT_TRUE(create(valid_request(), &created).ok());
  EXPECT_FALSE(created.session_id().empty());
  EXPECT_EQ(created.vehicle_id(), "mav-1");
  EXPECT_EQ(created.preset(), "reconstruction");
  EXPECT_EQ(created.mode(), ipp::v1::PLANNING_MODE_LOCK_STEP);
  EXPECT_EQ(created.seed(), 7u);
  EXPECT_EQ(created.target().SerializeAsString(), created.bounds().SerializeAsString());
  EXPECT_EQ(created.camera().intrinsics().width_px(), 640u);
  EXPECT_TRUE(created.camera().has_body_to_camera());
  EXPECT_EQ(created.max_budget_cpu_ms(), 1500.0) << "the server's limit, for clients' deadlines";
  EXPECT_EQ(created.max_budget_expansions(), 4321u) << "and for their budgets";
  EXPECT_EQ(created.max_query_points(), 50'000u) << "and for their queries";

  grpc::ClientContext get_context;
  ipp::v1::GetSessionRequest get;
  get.set_session_id(created.session_id());
  ipp::v1::Session fetched;
  ASSERT_TRUE(stub_->GetSession(&get_context, get, &fetched).ok());
  EXPECT_EQ(fetched.SerializeAsString(), created.SerializeAsString());

  ASSERT_EQ(list().sessions_size(), 1);

  grpc::ClientContext delete_context;
  ipp::v1::DeleteSessionRequest remove;
  remove.set_session_id(created.session_id());
  ipp::v1::DeleteSessionResponse removed;
  ASSERT_TRUE(stub_->DeleteSession(&delete_context, remove, &removed).ok());
  EXPECT_EQ(list().sessions_size(), 0);

  grpc::ClientContext again;
  EXPECT_EQ(stub_->GetSession(&again, get, &fetched).error_code(), StatusCode::NOT_FOUND);
}

TEST_F(PlannerServiceTest, EchoesTheResolvedConfigurationWithEveryFieldSet) {
  auto request = valid_request();
  request.set_preset("rh-nbvp");
  request.set_config_yaml("planner: {yaw_sections: 8}\nmap: {voxel_size_m: 0.2}");
  request.mutable_config()->mutable_planner()->set_max_edge_length_m(2.0);
  request.set_mode(ipp::v1::PLANNING_MODE_REAL_TIME);
  ipp::v1::Session session;
  ASSERT_TRUE(create(request, &session).ok());
  const auto& planner = session.config().planner();
  EXPECT_EQ(session.preset(), "rh-nbvp");
  EXPECT_EQ(planner.value(), ipp::v1::VALUE_KIND_EXPONENTIAL);
  EXPECT_EQ(planner.yaw_sections(), 8u);
  EXPECT_DOUBLE_EQ(planner.max_edge_length_m(), 2.0);
  EXPECT_DOUBLE_EQ(session.config().map().voxel_size_m(), 0.2);
  EXPECT_EQ(session.mode(), ipp::v1::PLANNING_MODE_REAL_TIME);
  const auto* descriptor = planner.GetDescriptor();
  for (int i = 0; i < descriptor->field_count(); ++i) {
    EXPECT_TRUE(planner.GetReflection()->HasField(planner, descriptor->field(i)));
  }
}

TEST_F(PlannerServiceTest, EveryInvalidRequestClassIsRejectedAndChangesNothing) {
  ipp::v1::Session existing;
  ASSERT_TRUE(create(valid_request("existing"), &existing).ok());
  constexpr auto kInvalid = StatusCode::INVALID_ARGUMENT;
  expect_create_rejected([](auto& r) { r.clear_vehicle_id(); }, kInvalid, "vehicle_id");
  expect_create_rejected([](auto& r) { r.clear_bounds(); }, kInvalid, "bounds");
  expect_create_rejected([](auto& r) { r.mutable_bounds()->mutable_max_m()->set_z(-1); }, kInvalid,
                         "bounds");
  expect_create_rejected([](auto& r) { r.mutable_bounds()->mutable_min_m()->set_x(NAN); }, kInvalid,
                         "bounds.min_m.x");
  expect_create_rejected([](auto& r) { r.mutable_target()->mutable_max_m()->set_x(50); }, kInvalid,
                         "target");
  expect_create_rejected([](auto& r) { r.mutable_camera()->mutable_intrinsics(); }, kInvalid,
                         "camera.intrinsics.width_px");
  expect_create_rejected(
      [](auto& r) {
        auto* q = r.mutable_camera()->mutable_body_to_camera()->mutable_orientation();
        q->set_w(0.5);
      },
      kInvalid, "camera");
  expect_create_rejected([](auto& r) { r.set_preset("greedy"); }, kInvalid, "preset");
  expect_create_rejected([](auto& r) { r.set_config_yaml("planner: {gian: x}"); }, kInvalid,
                         "config_yaml.planner.gian");
  expect_create_rejected([](auto& r) { r.set_config_yaml("planner: ["); }, kInvalid, "config_yaml");
  // Blank, so valid YAML, but not read at all.
  expect_create_rejected([](auto& r) { r.set_config_yaml(std::string(100'001, ' ')); },
                         StatusCode::RESOURCE_EXHAUSTED, "config_yaml");
  expect_create_rejected(
      [](auto& r) { r.mutable_config()->mutable_planner()->set_collision_radius_m(-1); }, kInvalid,
      "config.planner.collision_radius_m");
  expect_create_rejected(
      [](auto& r) { r.mutable_config()->mutable_map()->set_voxel_size_m(INFINITY); }, kInvalid,
      "config.map.voxel_size_m");
  // Valid each on its own, not together.
  expect_create_rejected([](auto& r) { r.set_config_yaml("planner: {collision_radius_m: 40}"); },
                         kInvalid, "config.planner.collision_radius_m");
  // The default camera's 5 m are 500 voxels of 1 cm.
  expect_create_rejected([](auto& r) { r.set_config_yaml("map: {voxel_size_m: 0.01}"); },
                         StatusCode::RESOURCE_EXHAUSTED, "camera.max_range_m");
  expect_create_rejected([](auto& r) { r.set_mode(static_cast<ipp::v1::PlanningMode>(9)); },
                         kInvalid, "mode");
  expect_create_rejected([](auto& r) { r.set_vehicle_id("existing"); }, StatusCode::ALREADY_EXISTS,
                         "vehicle_id");
  expect_create_rejected([](auto& r) { r.set_request_id(std::string(129, 'r')); }, kInvalid,
                         "request_id");
  expect_create_rejected([](auto& r) { r.set_request_id("one\ntwo"); }, kInvalid, "request_id");
  // Over a limit of the request's and malformed in its configuration: what
  // must be fixed is told, not what may pass later.
  expect_create_rejected(
      [](auto& r) {
        r.mutable_bounds()->mutable_max_m()->set_x(5000);
        r.set_config_yaml("planner: {max_edge_length_m: -1}");
      },
      kInvalid, "config_yaml.planner.max_edge_length_m");
  expect_create_rejected(
      [](auto& r) {
        // The default camera's 5 m are 500 voxels of 1 cm, over the limit.
        r.set_config_yaml(
            "map: {voxel_size_m: 0.01}\n"
            "planner: {max_edge_length_m: 150, collision_check_step_m: 0.001}");
      },
      kInvalid, "config.planner.collision_check_step_m");
}

TEST_F(PlannerServiceTest, AnOverlongValueIsNotEchoedWhole) {
  // gRPC carries the message in a header, which clients bound (8 KiB by
  // default): past it the client sees a RESOURCE_EXHAUSTED of its own.
  for (const auto& [mutate, field] :
       std::vector<std::pair<std::function<void(ipp::v1::CreateSessionRequest&)>, std::string>>{
           {[](auto& r) { r.set_preset(std::string(70'000, 'p')); }, "preset"},
           {[](auto& r) { r.set_config_yaml("planner: {gain: " + std::string(70'000, 'g') + "}"); },
            "config_yaml.planner.gain"},
       }) {
    auto request = valid_request();
    mutate(request);
    ipp::v1::Session session;
    const auto status = create(request, &session);
    EXPECT_EQ(status.error_code(), StatusCode::INVALID_ARGUMENT);
    EXPECT_EQ(status.error_message().rfind(field, 0), 0u) << status.error_message().substr(0, 200);
    EXPECT_LE(status.error_message().size(), kLongestStatusMessageBytes);
    EXPECT_TRUE(status.error_message().ends_with("bytes in all)")) << "cut, not left out";
    EXPECT_TRUE(create(valid_request(), &session).ok()) << "the next call on the channel";
    grpc::ClientContext context;
    ipp::v1::DeleteSessionRequest remove;
    remove.set_session_id(session.session_id());
    ipp::v1::DeleteSessionResponse removed;
    ASSERT_TRUE(stub_->DeleteSession(&context, remove, &removed).ok());
  }
}

// Fields this server does not know (a newer client's) are not refused, but
// neither kept nor echoed: 1.5 MB of them in each of three sessions would
// otherwise swell every ListSessions past the message limit (2 MiB here).
TEST_F(PlannerServiceTest, FieldsTheServerDoesNotKnowAreNeitherKeptNorEchoed) {
  for (const char* vehicle : {"a", "b", "c"}) {
    auto request = valid_request(vehicle);
    const std::string junk(500'000, 'j');
    for (google::protobuf::Message* part : std::initializer_list<google::protobuf::Message*>{
             request.mutable_bounds()->mutable_min_m(), request.mutable_config()->mutable_map(),
             &request}) {
      part->GetReflection()->MutableUnknownFields(part)->AddLengthDelimited(99, junk);
    }
    ipp::v1::Session session;
    const auto status = create(request, &session);
    ASSERT_TRUE(status.ok()) << status.error_message();
    EXPECT_LT(session.ByteSizeLong(), 10'000u);
  }
  const auto sessions = list();
  EXPECT_EQ(sessions.sessions_size(), 3);
  EXPECT_LT(sessions.ByteSizeLong(), 30'000u);
}

TEST_F(PlannerServiceTest, ARequestAskedAgainByItsRequestIdGetsTheSessionItCreated) {
  auto request = valid_request("radio");
  request.set_request_id("create-7f3a");
  ipp::v1::Session first;
  ASSERT_TRUE(create(request, &first).ok());
  ipp::v1::Session again;
  ASSERT_TRUE(create(request, &again).ok());
  EXPECT_EQ(again.session_id(), first.session_id());
  EXPECT_EQ(again.request_id(), "create-7f3a");
  EXPECT_EQ(again.created_unix_s(), first.created_unix_s());

  auto changed = request;
  changed.set_seed(request.seed() + 1);
  ipp::v1::Session refused;
  const auto status = create(changed, &refused);
  EXPECT_EQ(status.error_code(), StatusCode::ALREADY_EXISTS);
  EXPECT_EQ(status.error_message(), "request_id: 'create-7f3a' created session " +
                                        first.session_id() + " from another request");
  auto unnamed = request;
  unnamed.clear_request_id();
  EXPECT_EQ(create(unnamed, &refused).error_code(), StatusCode::ALREADY_EXISTS);
  EXPECT_EQ(list().sessions_size(), 1);
}

TEST_F(PlannerServiceTest, SessionIdsAreValidatedThenLookedUp) {
  ipp::v1::GetSessionRequest get;
  ipp::v1::Session session;
  {
    grpc::ClientContext context;
    EXPECT_EQ(stub_->GetSession(&context, get, &session).error_code(),
              StatusCode::INVALID_ARGUMENT);
  }
  get.set_session_id("s-0000000000000000");
  {
    grpc::ClientContext context;
    const auto status = stub_->GetSession(&context, get, &session);
    EXPECT_EQ(status.error_code(), StatusCode::NOT_FOUND);
    EXPECT_EQ(status.error_message().rfind("session_id", 0), 0u);
  }
  ipp::v1::DeleteSessionRequest remove;
  remove.set_session_id("bad id!");
  ipp::v1::DeleteSessionResponse removed;
  grpc::ClientContext context;
  EXPECT_EQ(stub_->DeleteSession(&context, remove, &removed).error_code(),
            StatusCode::INVALID_ARGUMENT);
}

TEST_F(PlannerServiceTest, ListFiltersByVehicle) {
  ipp::v1::Session session;
  ASSERT_TRUE(create(valid_request("a"), &session).ok());
  ASSERT_TRUE(create(valid_request("b"), &session).ok());
  grpc::ClientContext context;
  ipp::v1::ListSessionsRequest request;
  request.set_vehicle_id("b");
  ipp::v1::ListSessionsResponse response;
  ASSERT_TRUE(stub_->ListSessions(&context, request, &response).ok());
  ASSERT_EQ(response.sessions_size(), 1);
  EXPECT_EQ(response.sessions(0).vehicle_id(), "b");
}

TEST_F(PlannerServiceTest, SessionLimitIsResourceExhausted) {
  ipp::v1::Session session;
  for (const char* vehicle : {"a", "b", "c"})
    ASSERT_TRUE(create(valid_request(vehicle), &session).ok());
  expect_create_rejected([](auto& r) { r.set_vehicle_id("d"); }, StatusCode::RESOURCE_EXHAUSTED,
                         "the server holds its limit of 3 sessions");
}

TEST_F(PlannerServiceTest, TheDefaultCameraIsHeldToTheLimitsAsASentOneIs) {
  ServerConfig config;
  config.limits.max_image_pixels = 320 * 240;
  loopback_ = std::make_unique<testing::LoopbackServer>(config);
  stub_ = loopback_->stub.get();
  ipp::v1::Session session;
  const auto refused = create(valid_request(), &session);
  EXPECT_EQ(refused.error_code(), StatusCode::RESOURCE_EXHAUSTED);
  EXPECT_NE(refused.error_message().find("camera (default).intrinsics: 307200 pixels exceed"),
            std::string::npos)
      << refused.error_message();
  EXPECT_EQ(list().sessions_size(), 0);

  auto small = valid_request();
  auto* intrinsics = small.mutable_camera()->mutable_intrinsics();
  intrinsics->set_width_px(320);
  intrinsics->set_height_px(240);
  intrinsics->set_fx_px(160);
  intrinsics->set_fy_px(160);
  intrinsics->set_cx_px(160);
  intrinsics->set_cy_px(120);
  small.mutable_camera()->set_max_range_m(5.0);
  const auto created = create(small, &session);
  EXPECT_TRUE(created.ok()) << created.error_message();
}

TEST_F(PlannerServiceTest, OversizedMessagesAreResourceExhausted) {
  auto request = valid_request();
  request.set_config_yaml("# " + std::string(3 << 20, 'x'));
  ipp::v1::Session session;
  EXPECT_EQ(create(request, &session).error_code(), StatusCode::RESOURCE_EXHAUSTED);
  EXPECT_EQ(list().sessions_size(), 0);
}

TEST_F(PlannerServiceTest, WhileDrainingHealthIsNotServingAndNewWorkIsRefused) {
  EXPECT_EQ(health(""), HealthStatus::SERVING);
  EXPECT_EQ(health("ipp.v1.PlannerService"), HealthStatus::SERVING);
  ipp::v1::Session session;
  ASSERT_TRUE(create(valid_request(), &session).ok());

  server_->begin_drain();
  EXPECT_EQ(health(""), HealthStatus::NOT_SERVING);
  EXPECT_EQ(health("ipp.v1.PlannerService"), HealthStatus::NOT_SERVING);
  ipp::v1::Session refused;
  const auto status = create(valid_request("late"), &refused);
  EXPECT_EQ(status.error_code(), StatusCode::UNAVAILABLE);
  EXPECT_EQ(list().sessions_size(), 1) << "reads still work while draining";

  // New work is refused, worth asking again of the server that replaces
  // this one, and the session changes not.
  ipp::v1::SensorFrame frame;
  frame.set_session_id(session.session_id());
  frame.set_sequence_number(1);
  {
    grpc::ClientContext context;
    ipp::v1::FrameAck ack;
    const auto integrated = stub_->IntegrateFrame(&context, frame, &ack);
    EXPECT_EQ(integrated.error_code(), StatusCode::UNAVAILABLE) << integrated.error_message();
  }
  {
    grpc::ClientContext context;
    auto stream = stub_->StreamFrames(&context);
    ipp::v1::FrameAck ack;
    EXPECT_FALSE(stream->Write(frame) && stream->Read(&ack)) << "acknowledged while draining";
    const auto streamed = stream->Finish();
    EXPECT_EQ(streamed.error_code(), StatusCode::UNAVAILABLE) << streamed.error_message();
  }
  {
    grpc::ClientContext context;
    ipp::v1::NextTrajectoryRequest request;
    request.set_session_id(session.session_id());
    request.mutable_budget()->set_expansions(10);
    ipp::v1::NextTrajectoryResponse response;
    const auto planned = stub_->NextTrajectory(&context, request, &response);
    EXPECT_EQ(planned.error_code(), StatusCode::UNAVAILABLE) << planned.error_message();
  }
  grpc::ClientContext context;
  ipp::v1::GetStatsRequest stats_request;
  stats_request.set_session_id(session.session_id());
  ipp::v1::SessionStats stats;
  ASSERT_TRUE(stub_->GetStats(&context, stats_request, &stats).ok());
  EXPECT_EQ(stats.frames_received(), 0u);
}

TEST_F(PlannerServiceTest, UnknownHealthServiceIsNotFound) {
  auto stub = grpc::health::v1::Health::NewStub(channel_);
  grpc::ClientContext context;
  grpc::health::v1::HealthCheckRequest request;
  request.set_service("no.such.Service");
  HealthStatus response;
  EXPECT_EQ(stub->Check(&context, request, &response).error_code(), StatusCode::NOT_FOUND);
}

TEST(PlannerServerStart, RejectsMalformedListenAddresses) {
  for (const char* address : {"localhost", "127.0.0.1:", "127.0.0.1:99999", ":80"}) {
    ServerConfig config;
    config.listen = address;
    PlannerServer server(config);
    EXPECT_THROW(server.start(), std::runtime_error) << address;
  }
}

TEST(PlannerServerStart, SettingsBuiltInCodeAreHeldToTheLimitsToo) {
  ServerConfig config;
  config.limits.max_message_bytes = 16u << 20;
  try {
    PlannerServer server(config);
    FAIL() << "4K frames do not fit in 16 MiB messages";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("limits.max_image_pixels"), std::string::npos) << e.what();
  }
}

TEST(ServerThreads, AFrameStreamThatStaysSilentIsCancelledAndGivesItsThreadBack) {
  ServerConfig config;
  config.limits.max_sessions = 1;
  config.limits.max_server_threads = 4;
  config.limits.frame_stream_idle_s = 0.3;
  // Past the threads, as clients of their own would go.
  config.limits.max_frame_streams_per_client = 8;
  testing::LoopbackServer server(config);
  // Open and silent, as a client that keeps its connection but sends
  // nothing: without the limit, each would hold a server thread for good.
  std::vector<std::unique_ptr<grpc::ClientContext>> contexts;
  std::vector<std::unique_ptr<grpc::ClientReaderWriter<ipp::v1::SensorFrame, ipp::v1::FrameAck>>>
      streams;
  for (int i = 0; i < 8; ++i) {
    contexts.push_back(std::make_unique<grpc::ClientContext>());
    streams.push_back(server.stub->StreamFrames(contexts.back().get()));
  }
  // Those the thread limit let in are cancelled (without the limit, Read
  // would wait for good); gRPC refused the others.
  int cancelled = 0;
  for (auto& stream : streams) {
    ipp::v1::FrameAck ack;
    EXPECT_FALSE(stream->Read(&ack));
    const StatusCode code = stream->Finish().error_code();
    EXPECT_TRUE(code == StatusCode::CANCELLED || code == StatusCode::RESOURCE_EXHAUSTED) << code;
    cancelled += code == StatusCode::CANCELLED;
  }
  EXPECT_GT(cancelled, 0);
  grpc::ClientContext context;
  ipp::v1::ListSessionsResponse response;
  EXPECT_TRUE(server.stub->ListSessions(&context, {}, &response).ok())
      << "the threads the streams held are free again";
}

TEST(ServerThreads, CallsBeyondTheThreadLimitAreRefusedUntilStreamsEnd) {
  ServerConfig config;
  config.limits.max_sessions = 3;
  config.limits.max_server_threads = 8;
  // Past the threads, as clients of their own would go.
  config.limits.max_frame_streams_per_client = 16;
  testing::LoopbackServer server(config);
  const auto sessions_listed = [&] {
    grpc::ClientContext context;
    ipp::v1::ListSessionsResponse response;
    return server.stub->ListSessions(&context, {}, &response).error_code();
  };
  ASSERT_EQ(sessions_listed(), StatusCode::OK);
  // Frame streams left open and silent: each holds a server thread.
  struct Open {
    grpc::ClientContext context;
    std::unique_ptr<grpc::ClientReaderWriter<ipp::v1::SensorFrame, ipp::v1::FrameAck>> stream;
  };
  std::vector<std::unique_ptr<Open>> streams;
  for (int i = 0; i < 16; ++i) {
    streams.push_back(std::make_unique<Open>());
    streams.back()->stream = server.stub->StreamFrames(&streams.back()->context);
  }
  StatusCode refused = StatusCode::OK;
  for (int attempt = 0; attempt < 100 && refused == StatusCode::OK; ++attempt) {
    refused = sessions_listed();
    if (refused == StatusCode::OK) std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  EXPECT_EQ(refused, StatusCode::RESOURCE_EXHAUSTED);
  // gRPC's refusal names no setting; the CLI says which.
  client::ClientOptions options;
  options.server = server.server->address();
  options.reconnect_s = 0.0;
  try {
    client::PlannerCalls(options).list_sessions("");
    ADD_FAILURE() << "the CLI's call went through beyond the thread limit";
  } catch (const client::RpcError& error) {
    EXPECT_EQ(error.code(), StatusCode::RESOURCE_EXHAUSTED);
    EXPECT_NE(std::string(error.what()).find("limits.max_server_threads"), std::string::npos)
        << error.what();
  }
  for (auto& open : streams) {
    open->stream->WritesDone();
    open->stream->Finish();
  }
  StatusCode after = StatusCode::UNKNOWN;
  for (int attempt = 0; attempt < 100 && after != StatusCode::OK; ++attempt) {
    after = sessions_listed();
    if (after != StatusCode::OK) std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  EXPECT_EQ(after, StatusCode::OK) << "the threads are free once the streams have ended";
}

// One client's streams (all clients without tokens are one) are held to
// twice the sessions it may have, which leaves threads for calls.
TEST(ServerThreads, AClientsFrameStreamsBeyondItsLimitAreRefusedAndLeaveThreadsForCalls) {
  ServerConfig config;
  config.limits.max_sessions = 3;
  config.limits.max_server_threads = 8;
  testing::LoopbackServer server(config);
  struct Open {
    grpc::ClientContext context;
    std::unique_ptr<grpc::ClientReaderWriter<ipp::v1::SensorFrame, ipp::v1::FrameAck>> stream;
    // True once the server has read a frame of it: the stream holds its slot.
    bool answers() {
      ipp::v1::SensorFrame frame;
      frame.set_session_id("s-none");
      ipp::v1::FrameAck ack;
      return stream->Write(frame) && stream->Read(&ack) &&
             ack.outcome() == ipp::v1::FRAME_OUTCOME_REJECTED;
    }
  };
  const auto open = [&] {
    auto opened = std::make_unique<Open>();
    opened->stream = server.stub->StreamFrames(&opened->context);
    return opened;
  };
  std::vector<std::unique_ptr<Open>> streams;
  for (int i = 0; i < 6; ++i) {
    streams.push_back(open());
    ASSERT_TRUE(streams.back()->answers()) << "stream " << i;
  }
  auto beyond = open();
  EXPECT_FALSE(beyond->answers());
  const grpc::Status refused = beyond->stream->Finish();
  EXPECT_EQ(refused.error_code(), StatusCode::UNAVAILABLE);
  EXPECT_NE(refused.error_message().find("limits.max_frame_streams_per_client (6)"),
            std::string::npos)
      << refused.error_message();

  // The thread that refused the stream may not be back in the pool the
  // moment its refusal arrives.
  grpc::Status listed;
  for (int attempt = 0; attempt < 100; ++attempt) {
    grpc::ClientContext context;
    ipp::v1::ListSessionsResponse sessions;
    listed = server.stub->ListSessions(&context, {}, &sessions);
    if (listed.error_code() != StatusCode::RESOURCE_EXHAUSTED) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  EXPECT_TRUE(listed.ok()) << listed.error_message();

  streams.front()->stream->WritesDone();
  EXPECT_TRUE(streams.front()->stream->Finish().ok());
  auto next = open();
  EXPECT_TRUE(next->answers()) << "a stream ended gives its place back";
  for (auto* held : {&streams[1], &streams[2], &streams[3], &streams[4], &streams[5], &next}) {
    (*held)->stream->WritesDone();
    (*held)->stream->Finish();
  }
}

}  // namespace
}  // namespace ipp::service
