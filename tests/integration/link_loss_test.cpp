// A mission's link to the server dropping, and the CLI's: PlannerLink and
// the ipp commands against the real server through a relay whose
// connections are reset, as a radio link drops them.
#include <gtest/gtest.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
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
#include "support/analytic_scene.h"

namespace ipp::testing {
namespace {

using namespace std::chrono_literals;

class LinkLossTest : public ::testing::Test {
 protected:
  client::ClientOptions options(double reconnect_s) const {
    client::ClientOptions options;
    options.server = cutter_.address();
    options.reconnect_s = reconnect_s;
    options.timeout_s = 20.0;
    return options;
  }

  static ipp::v1::CreateSessionRequest session_request() {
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
  EXPECT_LT(waited, std::chrono::milliseconds(
                        3 * (client::kKeepaliveTime_ms + client::kKeepaliveTimeout_ms)));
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
  constexpr auto kOutage = 1500ms;
  const auto link = link_with_a_frame(30.0);
  const std::string id = link->session().session_id();
  const auto cli = [&](std::vector<std::string> args) {
    args.insert(args.begin(), {kCli, "--server", cutter_.address()});
    return run_command(args);
  };
  // A command whose link is down for kOutage as it starts. It must go through
  // well before gRPC's backup poller (every 5 s) would have completed a
  // connection attempt that nothing waits on.
  const auto while_down = [&](const auto& command) {
    cutter_.set_down(true);
    cutter_.cut();
    std::jthread restore([&] {
      std::this_thread::sleep_for(kOutage);
      cutter_.set_down(false);
    });
    const auto start = std::chrono::steady_clock::now();
    const auto result = command();
    EXPECT_LT(std::chrono::steady_clock::now() - start, kOutage + 3s);
    return result;
  };

  const auto refused = while_down([&] { return cli({"--reconnect-s", "0", "map", "stats", id}); });
  EXPECT_EQ(refused.exit_code, 1);
  EXPECT_NE(refused.err.find("GetStats failed (UNAVAILABLE)"), std::string::npos) << refused.err;
  EXPECT_EQ(refused.err.find("trying again"), std::string::npos) << refused.err;

  const auto stats = while_down([&] { return cli({"map", "stats", id}); });
  EXPECT_EQ(stats.exit_code, 0) << stats.err;
  EXPECT_NE(stats.out.find("1 integrated"), std::string::npos) << stats.out;
  EXPECT_NE(stats.err.find("GetStats failed (UNAVAILABLE)"), std::string::npos) << stats.err;
  EXPECT_NE(stats.err.find("trying again for up to 30 s"), std::string::npos) << stats.err;
  EXPECT_NE(stats.err.find("the link to the server is back"), std::string::npos) << stats.err;

  const std::string mesh =
      ::testing::TempDir() + "/ipp_link_loss_mesh_" + std::to_string(getpid()) + ".ply";
  const auto downloaded = while_down([&] { return cli({"map", "mesh", id, "--out", mesh}); });
  EXPECT_EQ(downloaded.exit_code, 0) << downloaded.err;
  EXPECT_GT(std::filesystem::file_size(mesh), 0u);
  std::filesystem::remove(mesh);

  const auto deleted = while_down([&] { return cli({"session", "delete", id}); });
  EXPECT_EQ(deleted.exit_code, 0) << deleted.err;
  EXPECT_NE(deleted.out.find("deleted " + id), std::string::npos) << deleted.out;
  const auto listed = cli({"session", "list"});
  EXPECT_NE(listed.out.find("no sessions"), std::string::npos) << listed.out << listed.err;
}

}  // namespace
}  // namespace ipp::testing
