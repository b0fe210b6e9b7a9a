// A mission's link to the server dropping, and the CLI's: PlannerLink and
// the ipp commands against the real server through a relay whose
// connections are reset, as a radio link drops them.
#include <grpcpp/security/server_credentials.h>
#include <grpcpp/server_builder.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <memory>
#include <thread>
#include <vector>

#include "integration/child_process.h"
#include "integration/link_cutter.h"
#include "integration/loopback_server.h"
#include "integration/sensor_frames.h"
#include "integration/server_process.h"
#include "mission/planner_link.h"
#include "planner_calls.h"
#include "support/analytic_scene.h"
#include "support/temp_file.h"

namespace ipp::testing {
namespace {

using namespace std::chrono_literals;

ipp::v1::CreateSessionRequest session_request() {
  ipp::v1::CreateSessionRequest request;
  request.set_vehicle_id("radio");
  request.set_preset("exploration");
  request.set_config_yaml("planner: {collision_radius_m: 0.4, clearing_radius_m: 1.0}");
  *request.mutable_bounds() = make_box(-5, -5, 0, 5, 5, 3);
  *request.mutable_camera() = camera_model(test_camera());
  request.set_seed(3);
  request.set_mode(ipp::v1::PLANNING_MODE_LOCK_STEP);
  return request;
}

class LinkLossTest : public ::testing::Test {
 protected:
  client::ClientOptions options(double reconnect_s) const {
    client::ClientOptions options;
    options.server = cutter_.address();
    options.reconnect_s = reconnect_s;
    options.timeout_s = 20.0;
    return options;
  }

  // A link whose session has integrated a first frame.
  std::unique_ptr<client::PlannerLink> link_with_a_frame(double reconnect_s) {
    auto link = std::make_unique<client::PlannerLink>(options(reconnect_s));
    link->create_session(session_request());
    link->send_frame(frame(0.0));
    link->wait_for_acks();
    return link;
  }

  ipp::v1::SensorFrame frame(double yaw) {
    const Eigen::Vector3d position(-1.0, -2.5, 1.5);
    const auto camera =
        look_at(position, position + Eigen::Vector3d(std::cos(yaw), std::sin(yaw), 0));
    return sensor_frame("", ++sequence_, scene_.render(test_camera(), camera));
  }

  LoopbackServer server_;
  LinkCutter cutter_{server_.server->address()};
  AnalyticScene scene_ = room_scene();
  uint64_t sequence_ = 0;
};

TEST_F(LinkLossTest, FramesAndAnswersGetThroughCutsNeitherLostNorDoubled) {
  client::PlannerLink link(options(20.0));
  link.create_session(session_request());
  for (int i = 0; i < 3; ++i) link.send_frame(frame(0.3 * i));
  link.wait_for_acks();
  cutter_.cut();
  for (int i = 3; i < 6; ++i) link.send_frame(frame(0.3 * i));
  // Frames on their way, some perhaps integrated, their acks lost.
  cutter_.cut();
  link.wait_for_acks();
  EXPECT_GT(link.next_trajectory(30).points_size(), 0);
  cutter_.cut();
  EXPECT_GT(link.next_trajectory(30).points_size(), 0);
  cutter_.cut();
  const auto stats = link.stats();
  EXPECT_EQ(stats.frames_integrated(), 6u) << "each frame once";
  EXPECT_EQ(stats.frames_rejected(), 0u);
  EXPECT_GE(cutter_.connections_cut(), 4);
  // A cut while no call is under way may go unnoticed: gRPC connects again
  // before the next call.
  EXPECT_GE(link.recoveries(), 1);
}

TEST_F(LinkLossTest, AnAnswerLostOnTheWayIsAskedForAgainNotPlannedTwice) {
  const auto link = link_with_a_frame(20.0);
  ASSERT_GT(link->next_trajectory(30).points_size(), 0);
  const auto expansions_before = link->stats().counters().at("expansions");
  // A budget the server works on for a while, cut in the middle.
  std::jthread cutter([&] {
    std::this_thread::sleep_for(200ms);
    cutter_.cut();
  });
  const auto start = std::chrono::steady_clock::now();
  const auto answer = link->next_trajectory(1000);
  const auto took = std::chrono::steady_clock::now() - start;
  ASSERT_GT(took, 200ms) << "the cut came after the answer";
  EXPECT_GT(answer.points_size(), 0);
  const auto stats = link->stats();
  EXPECT_EQ(stats.counters().at("trajectory_answers_repeated"), 1u);
  EXPECT_LE(stats.counters().at("expansions"), expansions_before + 1000) << "planned once";
}

// Out of radio range nothing resets the connection: keepalive pings must
// notice that the frame stream went silent.
TEST_F(LinkLossTest, ALinkThatGoesSilentIsNoticedAndRiddenOut) {
  const auto link = link_with_a_frame(60.0);
  cutter_.stall();
  // Without keepalive the wait would never end: reset the link after a
  // minute so that the test fails rather than hangs.
  std::atomic<bool> acknowledged = false;
  std::jthread watchdog([&](std::stop_token stop) {
    const auto give_up = std::chrono::steady_clock::now() + 60s;
    while (!stop.stop_requested() && std::chrono::steady_clock::now() < give_up) {
      std::this_thread::sleep_for(50ms);
    }
    if (!acknowledged) cutter_.cut();
  });
  const auto start = std::chrono::steady_clock::now();
  link->send_frame(frame(0.5));
  link->wait_for_acks();
  acknowledged = true;
  const auto waited = std::chrono::steady_clock::now() - start;
  watchdog.request_stop();
  EXPECT_LT(waited, std::chrono::milliseconds(client::kKeepaliveNotices_ms));
  EXPECT_EQ(link->stats().frames_integrated(), 2u);
  EXPECT_EQ(link->recoveries(), 1);
}

TEST_F(LinkLossTest, AnOutageLongerThanTheWindowFailsAndLaterCallsDoNotWaitAgain) {
  const auto link = link_with_a_frame(1.0);
  cutter_.set_down(true);
  cutter_.cut();
  const auto start = std::chrono::steady_clock::now();
  try {
    link->next_trajectory(30);
    FAIL() << "the server could not be reached";
  } catch (const client::RpcError& error) {
    EXPECT_EQ(error.code(), grpc::StatusCode::UNAVAILABLE) << error.what();
    EXPECT_NE(std::string(error.what()).find("of trying, --reconnect-s"), std::string::npos)
        << error.what();
  }
  const auto waited = std::chrono::steady_clock::now() - start;
  EXPECT_GE(waited, 900ms);
  EXPECT_LT(waited, 10s);
  const auto again = std::chrono::steady_clock::now();
  EXPECT_THROW(link->stats(), client::RpcError);
  EXPECT_LT(std::chrono::steady_clock::now() - again, 900ms) << "the link counts as lost";
  EXPECT_EQ(link->recoveries(), 0);
}

TEST_F(LinkLossTest, CliCommandsSafeToRepeatRideOutALinkThatIsDown) {
  const auto link = link_with_a_frame(30.0);
  const std::string id = link->session().session_id();
  const auto against_the_relay = [&](std::vector<std::string> args) {
    args.insert(args.begin(), {kCli, "--server", cutter_.address()});
    return args;
  };
  // The command starts with the link down, and it comes back once the
  // command says it is trying again. The command must go through soon
  // after: well before gRPC's backup poller (every 5 s) would complete a
  // connection attempt that nothing waits on.
  const auto ridden_out = [&](const std::vector<std::string>& args) {
    cutter_.set_down(true);
    cutter_.cut();
    ChildProcess command(against_the_relay(args));
    const auto warning = command.wait_for_stderr_line("trying again for up to 30 s", 20s);
    EXPECT_TRUE(warning && warning->find("(UNAVAILABLE)") != std::string::npos)
        << warning.value_or("no warning");
    cutter_.set_down(false);
    const auto restored = std::chrono::steady_clock::now();
    EXPECT_TRUE(command.wait_for_stderr_line("the link to the server is back", 20s));
    EXPECT_LT(std::chrono::steady_clock::now() - restored, 3s);
    return command.wait_for_exit(10s);
  };

  cutter_.set_down(true);
  cutter_.cut();
  const auto refused = run_command(against_the_relay({"--reconnect-s", "0", "map", "stats", id}));
  cutter_.set_down(false);
  EXPECT_EQ(refused.exit_code, 1);
  EXPECT_NE(refused.err.find("GetStats failed (UNAVAILABLE)"), std::string::npos) << refused.err;
  EXPECT_EQ(refused.err.find("trying again"), std::string::npos) << refused.err;

  EXPECT_EQ(ridden_out({"map", "stats", id}), 0);
  const TempFile mesh("ipp_link_loss_mesh_" + std::to_string(getpid()) + ".ply");
  EXPECT_EQ(ridden_out({"map", "mesh", id, "--out", mesh.path()}), 0);
  EXPECT_GT(std::filesystem::file_size(mesh.path()), 0u);
  EXPECT_EQ(ridden_out({"session", "delete", id}), 0);
  EXPECT_EQ(ridden_out({"session", "create", "--vehicle", "ground-1", "--bounds", "-5,-5,0,5,5,3"}),
            0);
  const auto listed = run_command(against_the_relay({"session", "list"}));
  EXPECT_EQ(listed.out.find(id), std::string::npos) << listed.out << listed.err;
  EXPECT_NE(listed.out.find("ground-1"), std::string::npos) << listed.out << listed.err;
}

TEST_F(LinkLossTest, ACreationWhoseAnswerIsLostIsAskedAgainAndGetsItsSession) {
  client::PlannerCalls calls(options(20.0));
  ASSERT_EQ(calls.list_sessions("").sessions_size(), 0);
  // Asked past the relay.
  const auto sessions_on_the_server = [&] {
    grpc::ClientContext context;
    ipp::v1::ListSessionsResponse listed;
    EXPECT_TRUE(server_.stub->ListSessions(&context, {}, &listed).ok());
    return listed.sessions_size();
  };
  cutter_.lose_answers_until_cut();
  std::jthread cutter([&] {
    const auto give_up = std::chrono::steady_clock::now() + 10s;
    while (sessions_on_the_server() == 0 && std::chrono::steady_clock::now() < give_up) {
      std::this_thread::sleep_for(20ms);
    }
    // The server may list the session before its answer is sent: the cut
    // ends the losing, so that the answer cannot get through in between.
    cutter_.cut();
  });
  const auto session = calls.create_session(session_request());
  cutter.join();
  EXPECT_EQ(calls.recoveries(), 1);
  EXPECT_EQ(sessions_on_the_server(), 1);
  EXPECT_EQ(calls.get_session(session.session_id()).request_id(), session.request_id());
}

TEST_F(LinkLossTest, ASessionIsCreatedOverALinkThatIsDownAtFirst) {
  client::PlannerLink link(options(20.0));
  cutter_.set_down(true);
  std::jthread restore([&] {
    std::this_thread::sleep_for(1s);
    cutter_.set_down(false);
  });
  const auto& session = link.create_session(session_request());
  EXPECT_FALSE(session.session_id().empty());
  EXPECT_EQ(session.request_id().rfind("create-", 0), 0u) << session.request_id();
  EXPECT_EQ(link.recoveries(), 1);
  link.send_frame(frame(0.0));
  link.wait_for_acks();
  EXPECT_EQ(link.stats().frames_integrated(), 1u);
}

TEST(IdleFrameStreamTest, AStreamTheServerCancelledForSilenceIsReplacedAndNoFrameIsLost) {
  // As while the vehicle waits for a long plan, or the mission's last
  // evaluation: the frame stream idles past the server's limit.
  service::ServerConfig config;
  // Well above a frame's integration, which the idle clock counts too, even
  // on a loaded machine (at 0.5 s, three runs of the test beside a mission
  // series took one for silence).
  config.limits.frame_stream_idle_s = 1.0;
  LoopbackServer server(config);
  client::ClientOptions options;
  options.server = server.server->address();
  options.timeout_s = 20.0;
  client::PlannerLink link(options);
  link.create_session(session_request());
  const AnalyticScene scene = room_scene();
  const auto frame = [&](uint64_t sequence, double yaw) {
    const Eigen::Vector3d position(-1.0, -2.5, 1.5);
    return sensor_frame(
        "", sequence,
        scene.render(
            test_camera(),
            look_at(position, position + Eigen::Vector3d(std::cos(yaw), std::sin(yaw), 0))));
  };
  link.send_frame(frame(1, 0.0));
  link.wait_for_acks();
  for (uint64_t sequence = 2; sequence <= 3; ++sequence) {
    std::this_thread::sleep_for(2500ms);
    link.send_frame(frame(sequence, 0.5 * static_cast<double>(sequence)));
    link.wait_for_acks();
  }
  EXPECT_EQ(link.stats().frames_integrated(), 3u);
  EXPECT_EQ(link.recoveries(), 0) << "not an outage of the link";
  EXPECT_FALSE(link.next_trajectory(50).points().empty());
}

// Out of radio range nothing resets a client's connection: the server's own
// pings end its calls (each holds a thread and, a frame stream, a slot), also
// once they have carried nothing for many pings (some gRPC versions stop
// pinging a server's connection after two without data).
TEST(ServerKeepaliveTest, TheCallsOfAClientGoneSilentEndHoweverLongTheyIdled) {
  service::ServerConfig config;
  config.keepalive_time_s = 0.3;
  config.keepalive_timeout_s = 0.5;
  config.limits.max_frame_streams_per_client = 1;
  LoopbackServer server(config);
  LinkCutter cutter(server.server->address());
  // Without keepalive of its own: the server's pings must find the silence.
  const auto relayed = ipp::v1::PlannerService::NewStub(
      grpc::CreateChannel(cutter.address(), grpc::InsecureChannelCredentials()));
  // Whether a frame stream gets past the slot (an empty frame is rejected
  // within it).
  const auto stream_admitted = [](ipp::v1::PlannerService::Stub& stub) {
    grpc::ClientContext context;
    context.set_deadline(std::chrono::system_clock::now() + 5s);
    auto stream = stub.StreamFrames(&context);
    ipp::v1::FrameAck ack;
    const bool acknowledged = stream->Write(ipp::v1::SensorFrame{}) && stream->Read(&ack);
    stream->WritesDone();
    return stream->Finish().ok() && acknowledged;
  };
  grpc::ClientContext idling;
  auto idle = relayed->StreamFrames(&idling);
  ipp::v1::FrameAck ack;
  ASSERT_TRUE(idle->Write(ipp::v1::SensorFrame{}) && idle->Read(&ack));
  std::this_thread::sleep_for(3s);
  ASSERT_FALSE(stream_admitted(*server.stub)) << "the idle stream holds the slot";
  cutter.stall();
  const auto stalled = std::chrono::steady_clock::now();
  bool admitted = false;
  while (!admitted && std::chrono::steady_clock::now() - stalled < 20s) {
    admitted = stream_admitted(*server.stub);
    if (!admitted) std::this_thread::sleep_for(100ms);
  }
  EXPECT_TRUE(admitted) << "the silent client's stream still holds the slot after 20 s";
  idling.TryCancel();
}

// A server that stays connected but takes frames and never acknowledges
// them, or takes none at all: a process that hangs, not a link that drops.
// Or one that cancels every frame stream at once.
class StalledPlanner final : public ipp::v1::PlannerService::Service {
 public:
  enum class Streams { kReadNeverAcknowledged, kNeverRead, kCancelled };
  explicit StalledPlanner(Streams streams) : streams_(streams) {}

  grpc::Status CreateSession(grpc::ServerContext*, const ipp::v1::CreateSessionRequest*,
                             ipp::v1::Session* session) override {
    session->set_session_id("stalled");
    return grpc::Status::OK;
  }
  grpc::Status DeleteSession(grpc::ServerContext*, const ipp::v1::DeleteSessionRequest*,
                             ipp::v1::DeleteSessionResponse*) override {
    return grpc::Status::OK;
  }
  grpc::Status StreamFrames(
      grpc::ServerContext* context,
      grpc::ServerReaderWriter<ipp::v1::FrameAck, ipp::v1::SensorFrame>* stream) override {
    ++streams_opened_;
    ipp::v1::SensorFrame frame;
    switch (streams_) {
      case Streams::kReadNeverAcknowledged:
        while (stream->Read(&frame)) ++frames_read_;
        break;
      case Streams::kNeverRead:
        while (!context->IsCancelled()) std::this_thread::sleep_for(10ms);
        break;
      case Streams::kCancelled:
        return {grpc::StatusCode::CANCELLED, "cancelled at once"};
    }
    return grpc::Status::OK;
  }
  int frames_read() const { return frames_read_; }
  int streams_opened() const { return streams_opened_; }

 private:
  const Streams streams_;
  std::atomic<int> frames_read_ = 0;
  std::atomic<int> streams_opened_ = 0;
};

// `service` on a free port of the loopback, whose number goes to `port`.
std::unique_ptr<grpc::Server> serve_on_loopback(grpc::Service& service, int& port) {
  grpc::ServerBuilder builder;
  builder.AddListeningPort("127.0.0.1:0", grpc::InsecureServerCredentials(), &port);
  // The client's keepalive pings, welcome as ipp-server welcomes them.
  builder.AddChannelArgument(GRPC_ARG_HTTP2_MIN_RECV_PING_INTERVAL_WITHOUT_DATA_MS, 5000);
  builder.RegisterService(&service);
  return builder.BuildAndStart();
}

client::ClientOptions loopback_options(int port, double timeout_s) {
  client::ClientOptions options;
  options.server = "127.0.0.1:" + std::to_string(port);
  options.timeout_s = timeout_s;
  return options;
}

// A stall is never called before keepalive may have found a silent link
// (which is an outage to ride out): with --timeout-s at 1 s, after
// kKeepaliveNotices_ms.
void expect_stall_fails_the_stream(bool reads_frames) {
  SCOPED_TRACE(reads_frames ? "frames read, never acknowledged" : "frames never read");
  constexpr auto kKeepaliveNotices = std::chrono::milliseconds(client::kKeepaliveNotices_ms);
  StalledPlanner service(reads_frames ? StalledPlanner::Streams::kReadNeverAcknowledged
                                      : StalledPlanner::Streams::kNeverRead);
  int port = 0;
  const auto server = serve_on_loopback(service, port);
  ASSERT_NE(port, 0);
  client::ClientOptions options = loopback_options(port, 1.0);
  options.reconnect_s = 20.0;
  client::PlannerLink link(options);
  link.create_session({});
  // Without a watchdog the wait would never end: shut the server down after
  // two minutes so that the test fails rather than hangs.
  std::jthread guard([&](std::stop_token stop) {
    const auto give_up = std::chrono::steady_clock::now() + 120s;
    while (!stop.stop_requested() && std::chrono::steady_clock::now() < give_up) {
      std::this_thread::sleep_for(50ms);
    }
    if (!stop.stop_requested()) server->Shutdown(std::chrono::system_clock::now());
  });
  const AnalyticScene scene = room_scene();
  const auto frame =
      sensor_frame("", 0, scene.render(test_camera(640, 480), look_at({0, 0, 1.5}, {1, 0, 1.5})));
  const auto start = std::chrono::steady_clock::now();
  constexpr uint64_t kFrames = 16;
  uint64_t sent = 0;
  try {
    // Frames of 1.2 MB: a server that reads none leaves the stream's
    // flow-control window full, and a write blocks.
    for (uint64_t i = 1; i <= kFrames; ++i) {
      auto numbered = frame;
      numbered.set_sequence_number(i);
      link.send_frame(std::move(numbered));
      ++sent;
    }
    link.wait_for_acks();
    ADD_FAILURE() << "no frame was acknowledged";
  } catch (const client::RpcError& error) {
    EXPECT_EQ(error.code(), grpc::StatusCode::DEADLINE_EXCEEDED) << error.what();
    EXPECT_NE(
        std::string(error.what())
            .find(
                "for 45 s (what keepalive may take to find a silent link, more than --timeout-s)"),
        std::string::npos)
        << error.what();
  }
  const auto waited = std::chrono::steady_clock::now() - start;
  EXPECT_GE(waited, kKeepaliveNotices - 1s);
  EXPECT_LT(waited, kKeepaliveNotices + 30s) << "the stall is not ridden out as an outage";
  EXPECT_EQ(link.recoveries(), 0);
  if (reads_frames) {
    EXPECT_EQ(service.frames_read(), static_cast<int>(kFrames));
  } else {
    EXPECT_LT(sent, kFrames) << "a write blocked";
  }
  guard.request_stop();
}

TEST(StalledServerTest, AServerThatCancelsEveryFrameStreamFailsItAfterOneNewStream) {
  StalledPlanner service(StalledPlanner::Streams::kCancelled);
  int port = 0;
  const auto server = serve_on_loopback(service, port);
  ASSERT_NE(port, 0);
  client::PlannerLink link(loopback_options(port, 20.0));
  link.create_session({});
  const AnalyticScene scene = room_scene();
  try {
    link.send_frame(
        sensor_frame("", 1, scene.render(test_camera(), look_at({0, 0, 1.5}, {1, 0, 1.5}))));
    link.wait_for_acks();
    ADD_FAILURE() << "no frame was acknowledged";
  } catch (const client::RpcError& error) {
    EXPECT_EQ(error.code(), grpc::StatusCode::CANCELLED) << error.what();
  }
  EXPECT_EQ(service.streams_opened(), 2) << "one new stream, not one after another";
}

TEST(StalledServerTest, FramesNotTakenOrNotAcknowledgedFailTheStream) {
  // Side by side: each waits for the stall.
  std::jthread unread([] { expect_stall_fails_the_stream(false); });
  expect_stall_fails_the_stream(true);
}

}  // namespace
}  // namespace ipp::testing
