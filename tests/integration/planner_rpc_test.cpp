// The planner through gRPC: a vehicle in an analytic room streams what it
// sees and flies what NextTrajectory hands out.
#include <grpcpp/create_channel.h>
#include <gtest/gtest.h>

#include <functional>
#include <future>
#include <optional>
#include <thread>

#include "integration/loopback_server.h"
#include "integration/sensor_frames.h"
#include "ipp/v1/planner_service.grpc.pb.h"
#include "service/planner_server.h"
#include "service/session.h"
#include "support/analytic_scene.h"

namespace ipp::testing {
namespace {

using grpc::StatusCode;

class PlannerRpcTest : public ::testing::Test {
 protected:
  void SetUp() override {
    service::ServerConfig config;
    config.limits.max_budget_expansions = 500;
    serve_with(config);
  }

  // A server of these settings in place of the one before.
  void serve_with(const service::ServerConfig& config) {
    loopback_ = std::make_unique<LoopbackServer>(config);
    stub_ = loopback_->stub.get();
  }

  std::string create(const std::string& vehicle, ipp::v1::PlanningMode mode, uint64_t seed = 5) {
    ipp::v1::CreateSessionRequest request;
    request.set_vehicle_id(vehicle);
    request.set_preset("exploration");
    request.set_config_yaml("planner: {collision_radius_m: 0.4, clearing_radius_m: 1.0}");
    *request.mutable_bounds() = make_box(-5, -5, 0, 5, 5, 3);
    *request.mutable_camera() = camera_model(test_camera());
    request.set_seed(seed);
    request.set_mode(mode);
    grpc::ClientContext context;
    ipp::v1::Session session;
    EXPECT_TRUE(stub_->CreateSession(&context, request, &session).ok());
    return session.session_id();
  }

  // A lock-step session with one frame, from the room's usual start.
  std::string sensed_lock_step_session(const std::string& vehicle) {
    const std::string session = create(vehicle, ipp::v1::PLANNING_MODE_LOCK_STEP);
    sense(session, {-1.0, -2.5, 1.5}, 0.0);
    return session;
  }

  void sense(const std::string& session, const Eigen::Vector3d& position, double yaw) {
    sense_as(session, ++sequence_, position, yaw);
  }
  void sense_as(const std::string& session, uint64_t sequence_number,
                const Eigen::Vector3d& position, double yaw) {
    const auto camera =
        look_at(position, position + Eigen::Vector3d(std::cos(yaw), std::sin(yaw), 0));
    grpc::ClientContext context;
    ipp::v1::FrameAck ack;
    ASSERT_TRUE(
        stub_
            ->IntegrateFrame(
                &context,
                sensor_frame(session, sequence_number, scene_.render(test_camera(), camera)), &ack)
            .ok());
    ASSERT_EQ(ack.outcome(), ipp::v1::FRAME_OUTCOME_INTEGRATED);
  }

  grpc::Status next(const std::string& session, std::optional<uint32_t> expansions,
                    ipp::v1::NextTrajectoryResponse* response, uint64_t request_number = 0) {
    ipp::v1::NextTrajectoryRequest request;
    request.set_session_id(session);
    if (expansions) request.mutable_budget()->set_expansions(*expansions);
    request.set_request_number(request_number);
    grpc::ClientContext context;
    return stub_->NextTrajectory(&context, request, response);
  }

  // Flies `steps` segments, sensing along the way; returns their end points.
  std::vector<Eigen::Vector3d> fly(const std::string& session, int steps) {
    Eigen::Vector3d position(-1.0, -2.5, 1.5);
    double yaw = 0.0;
    sense(session, position, yaw);
    std::vector<Eigen::Vector3d> ends;
    for (int step = 0; step < steps; ++step) {
      ipp::v1::NextTrajectoryResponse response;
      const auto status = next(session, 30, &response);
      EXPECT_TRUE(status.ok()) << status.error_message();
      for (int i = 0; i < response.points_size(); ++i) {
        const auto& p = response.points(i);
        position = {p.position_m().x(), p.position_m().y(), p.position_m().z()};
        yaw = p.yaw_rad();
        EXPECT_GT(scene_.surface_distance(position), 0.3) << position.transpose();
        if (i % 5 == 4 || i + 1 == response.points_size()) sense(session, position, yaw);
      }
      ends.push_back(position);
    }
    return ends;
  }

  ipp::v1::SessionStats stats(const std::string& session) {
    grpc::ClientContext context;
    ipp::v1::GetStatsRequest request;
    request.set_session_id(session);
    ipp::v1::SessionStats response;
    EXPECT_TRUE(stub_->GetStats(&context, request, &response).ok());
    return response;
  }

  grpc::Status delete_session(const std::string& session) {
    grpc::ClientContext context;
    ipp::v1::DeleteSessionRequest request;
    request.set_session_id(session);
    ipp::v1::DeleteSessionResponse deleted;
    return stub_->DeleteSession(&context, request, &deleted);
  }

  ipp::v1::GetTreeResponse tree(const std::string& session) {
    grpc::ClientContext context;
    ipp::v1::GetTreeRequest request;
    request.set_session_id(session);
    ipp::v1::GetTreeResponse response;
    EXPECT_TRUE(stub_->GetTree(&context, request, &response).ok());
    return response;
  }

  AnalyticScene scene_ = room_scene();
  uint64_t sequence_ = 0;
  std::unique_ptr<LoopbackServer> loopback_;
  ipp::v1::PlannerService::Stub* stub_ = nullptr;
};

TEST_F(PlannerRpcTest, PlanningBeforeAnyFrameIsAFailedPrecondition) {
  const auto session = create("early", ipp::v1::PLANNING_MODE_LOCK_STEP);
  ipp::v1::NextTrajectoryResponse response;
  EXPECT_EQ(next(session, 10, &response).error_code(), StatusCode::FAILED_PRECONDITION);
  EXPECT_EQ(tree(session).nodes_size(), 0);
}

TEST_F(PlannerRpcTest, BudgetsAreValidated) {
  const auto lock_step = create("budget", ipp::v1::PLANNING_MODE_LOCK_STEP);
  sense(lock_step, {-1.0, -2.5, 1.5}, 0.0);
  ipp::v1::NextTrajectoryResponse response;
  auto status = next(lock_step, std::nullopt, &response);
  EXPECT_EQ(status.error_code(), StatusCode::INVALID_ARGUMENT);
  EXPECT_EQ(status.error_message().rfind("budget", 0), 0u);
  status = next(lock_step, 501, &response);
  EXPECT_EQ(status.error_code(), StatusCode::RESOURCE_EXHAUSTED);
  EXPECT_EQ(status.error_message().rfind("budget.expansions", 0), 0u);
  ipp::v1::NextTrajectoryRequest over_time;
  over_time.set_session_id(lock_step);
  over_time.mutable_budget()->set_cpu_time_ms(1e5);
  {
    grpc::ClientContext context;
    status = stub_->NextTrajectory(&context, over_time, &response);
  }
  EXPECT_EQ(status.error_code(), StatusCode::RESOURCE_EXHAUSTED);
  EXPECT_EQ(status.error_message(), "budget.cpu_time_ms: exceeds the server limit of 60000 ms");
  ipp::v1::NextTrajectoryRequest request;
  request.set_session_id(lock_step);
  request.mutable_budget()->set_cpu_time_ms(NAN);
  grpc::ClientContext context;
  EXPECT_EQ(stub_->NextTrajectory(&context, request, &response).error_code(),
            StatusCode::INVALID_ARGUMENT);
  EXPECT_EQ(tree(lock_step).nodes_size(), 0) << "rejected requests planned nothing";
}

TEST_F(PlannerRpcTest, ABudgetOfExpansionsStopsAtTheServersTimeLimit) {
  // A server whose time limit no expansion fits in: a budget the count
  // allows is cut, and the answer still comes.
  service::ServerConfig config;
  config.limits.max_budget_cpu_ms = 1e-6;
  serve_with(config);
  const auto session = sensed_lock_step_session("hurried");
  ipp::v1::NextTrajectoryResponse response;
  const auto status = next(session, 500, &response);
  ASSERT_TRUE(status.ok()) << status.error_message();
  EXPECT_GT(response.points_size(), 0);
  const auto counters = stats(session).counters();
  EXPECT_EQ(counters.at("expansion_budgets_cut"), 1u);
  EXPECT_EQ(counters.count("expansions"), 0u) << "no expansion began";
}

// A lock-step budget of CPU time spent in the background; the call's
// status when it ends and how long it took.
struct BudgetCall {
  grpc::ClientContext context;
  grpc::Status status;
  std::chrono::steady_clock::duration took{};
  std::jthread thread;
  BudgetCall(ipp::v1::PlannerService::Stub* stub, const std::string& session, double cpu_ms,
             uint64_t request_number = 0)
      : thread([this, stub, session, cpu_ms, request_number] {
          ipp::v1::NextTrajectoryRequest request;
          request.set_session_id(session);
          request.set_request_number(request_number);
          request.mutable_budget()->set_cpu_time_ms(cpu_ms);
          ipp::v1::NextTrajectoryResponse response;
          const auto start = std::chrono::steady_clock::now();
          status = stub->NextTrajectory(&context, request, &response);
          took = std::chrono::steady_clock::now() - start;
        }) {}
  void wait() { thread.join(); }
};

// Until the server says a budget of the session is under way: what a test
// does next happens to a budget being spent, not to a call still in flight.
// Whether the session's description comes to satisfy `holds` within 30 s
// (GetSession waits for no map).
bool description_comes_to(ipp::v1::PlannerService::Stub* stub, const std::string& session,
                          const std::function<bool(const ipp::v1::Session&)>& holds) {
  const auto give_up = std::chrono::steady_clock::now() + std::chrono::seconds(30);
  while (std::chrono::steady_clock::now() < give_up) {
    grpc::ClientContext context;
    ipp::v1::GetSessionRequest request;
    request.set_session_id(session);
    ipp::v1::Session described;
    if (stub->GetSession(&context, request, &described).ok() && holds(described)) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  return false;
}

void wait_until_budget_under_way(ipp::v1::PlannerService::Stub* stub, const std::string& session) {
  ASSERT_TRUE(description_comes_to(
      stub, session, [](const ipp::v1::Session& s) { return s.budgets_under_way() > 0; }))
      << "no budget of " << session << " under way";
}

TEST_F(PlannerRpcTest, AShutdownGivesUpABudgetUnderWayAtItsDeadline) {
  service::ServerConfig config;
  config.drain_period_s = 0.0;
  config.shutdown_deadline_s = 0.2;
  serve_with(config);
  const auto session = sensed_lock_step_session("late");
  BudgetCall call(stub_, session, 20'000.0);
  wait_until_budget_under_way(stub_, session);
  const auto start = std::chrono::steady_clock::now();
  loopback_->server->shutdown();
  // Not the 20 s of the budget (at least that in wall time): a shutdown
  // that waited for it held a stopping pod past its grace period.
  EXPECT_LT(std::chrono::steady_clock::now() - start, std::chrono::seconds(10));
  call.wait();
  // gRPC's own answer to a call its server cancelled: worth asking again.
  EXPECT_EQ(call.status.error_code(), StatusCode::UNAVAILABLE) << call.status.error_message();
}

// Nobody could take the segment, and the budget would hold a thread, the
// session's map and its planner for up to max_budget_cpu_ms after the
// session's slot went to another.
TEST_F(PlannerRpcTest, DeletingASessionEndsTheBudgetItIsSpending) {
  const auto session = sensed_lock_step_session("deleted");
  BudgetCall call(stub_, session, 20'000.0);
  wait_until_budget_under_way(stub_, session);
  ASSERT_TRUE(delete_session(session).ok());
  call.wait();
  EXPECT_EQ(call.status.error_code(), StatusCode::NOT_FOUND) << call.status.error_message();
  EXPECT_NE(call.status.error_message().find("ended"), std::string::npos)
      << call.status.error_message();
  EXPECT_LT(call.took, std::chrono::seconds(10)) << "not the budget's 20 s";
}

// Acknowledged as integrated, it would be taken for kept by a client that
// learns only at its next call that the session is gone.
TEST_F(PlannerRpcTest, AFrameWaitingWhileItsSessionIsDeletedIsNotAcknowledged) {
  const auto session = sensed_lock_step_session("left");
  BudgetCall call(stub_, session, 20'000.0);
  wait_until_budget_under_way(stub_, session);
  const Eigen::Vector3d position(-1.0, -2.0, 1.5);
  const auto frame =
      sensor_frame(session, 100, scene_.render(test_camera(), look_at(position, {1.0, -2.0, 1.5})));
  grpc::Status frame_status;
  ipp::v1::FrameAck ack;
  std::jthread sender([&] {
    grpc::ClientContext context;
    frame_status = stub_->IntegrateFrame(&context, frame, &ack);
  });
  // Time for it to reach the lock the budget holds; one that arrives after
  // the deletion finds no session, and the same answer.
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  ASSERT_TRUE(delete_session(session).ok());
  sender.join();
  call.wait();
  EXPECT_EQ(frame_status.error_code(), StatusCode::NOT_FOUND)
      << "acknowledged " << ipp::v1::FrameOutcome_Name(ack.outcome());
}

// Calls that wait for the map while a budget is spent give their server
// thread back once their client is gone, not when the budget ends.
TEST_F(PlannerRpcTest, CallsWaitingForTheMapGiveTheirThreadsBackWhenTheirClientsGiveUp) {
  service::ServerConfig config;
  config.limits.max_sessions = 3;
  config.limits.max_server_threads = 8;
  serve_with(config);
  const auto session = sensed_lock_step_session("busy");
  BudgetCall budget(stub_, session, 20'000.0);
  wait_until_budget_under_way(stub_, session);
  {
    std::vector<std::jthread> impatient;
    for (int i = 0; i < 12; ++i) {
      impatient.emplace_back([this, &session] {
        grpc::ClientContext context;
        context.set_deadline(std::chrono::system_clock::now() + std::chrono::milliseconds(300));
        ipp::v1::GetStatsRequest request;
        request.set_session_id(session);
        ipp::v1::SessionStats response;
        const auto status = stub_->GetStats(&context, request, &response);
        EXPECT_NE(status.error_code(), StatusCode::OK);
      });
    }
  }
  const auto sessions_listed = [this] {
    grpc::ClientContext context;
    ipp::v1::ListSessionsResponse response;
    return stub_->ListSessions(&context, {}, &response).error_code();
  };
  StatusCode listed = sessions_listed();
  for (int attempt = 0; attempt < 40 && listed != StatusCode::OK; ++attempt) {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    listed = sessions_listed();
  }
  EXPECT_EQ(listed, StatusCode::OK) << "threads still held while the budget runs";
  budget.context.TryCancel();
  budget.wait();
  EXPECT_LT(budget.took, std::chrono::seconds(10)) << "given up, not spent";
}

// A call that would wait for a session's map beside max_waiting_calls others
// is refused at once, and the places free up as waiting calls give up.
TEST_F(PlannerRpcTest, CallsBeyondTheWaitingLimitAreRefusedAtOnce) {
  service::ServerConfig config;
  config.limits.max_waiting_calls = 2;
  serve_with(config);
  const auto session = sensed_lock_step_session("crowded");
  BudgetCall budget(stub_, session, 20'000.0);
  wait_until_budget_under_way(stub_, session);
  const auto stats_within = [this, &session](std::chrono::milliseconds deadline) {
    grpc::ClientContext context;
    context.set_deadline(std::chrono::system_clock::now() + deadline);
    ipp::v1::GetStatsRequest request;
    request.set_session_id(session);
    ipp::v1::SessionStats response;
    return stub_->GetStats(&context, request, &response);
  };
  {
    std::vector<std::jthread> waiting;
    for (int i = 0; i < 2; ++i) {
      waiting.emplace_back([&stats_within] {
        EXPECT_EQ(stats_within(std::chrono::milliseconds(3000)).error_code(),
                  StatusCode::DEADLINE_EXCEEDED);
      });
    }
    ASSERT_TRUE(description_comes_to(
        stub_, session, [](const ipp::v1::Session& s) { return s.calls_waiting() == 2; }));
    const auto refused = stats_within(std::chrono::milliseconds(1000));
    EXPECT_EQ(refused.error_code(), StatusCode::RESOURCE_EXHAUSTED);
    EXPECT_EQ(refused.error_message(),
              "session has 2 calls waiting for its map (limits.max_waiting_calls); retry later");
  }
  // Given up, they give their places back (the server notices within its
  // poll): a call waits again, until its own deadline.
  ASSERT_TRUE(description_comes_to(
      stub_, session, [](const ipp::v1::Session& s) { return s.calls_waiting() == 0; }));
  const auto waited = stats_within(std::chrono::milliseconds(300));
  EXPECT_EQ(waited.error_code(), StatusCode::DEADLINE_EXCEEDED) << waited.error_message();
  budget.context.TryCancel();
  budget.wait();
}

// Exports wait for the map as the other calls do: one given up while it
// waits gives its export slot back then, and one whose session ends
// meanwhile sends nothing.
TEST_F(PlannerRpcTest, AnExportWaitingForTheMapStopsWhenGivenUpOrItsSessionEnds) {
  service::ServerConfig config;
  config.limits.max_concurrent_exports = 2;
  serve_with(config);
  const auto busy = sensed_lock_step_session("busy");
  const auto idle = sensed_lock_step_session("idle");
  const auto exported = [this](const std::string& session, bool mesh,
                               std::optional<std::chrono::milliseconds> deadline) {
    grpc::ClientContext context;
    if (deadline) context.set_deadline(std::chrono::system_clock::now() + *deadline);
    ipp::v1::GetMeshRequest mesh_request;
    mesh_request.set_session_id(session);
    ipp::v1::GetOccupancyMapRequest map_request;
    map_request.set_session_id(session);
    map_request.set_format(ipp::v1::OCCUPANCY_FORMAT_OCTOMAP_BT);
    auto reader = mesh ? stub_->GetMesh(&context, mesh_request)
                       : stub_->GetOccupancyMap(&context, map_request);
    ipp::v1::FileChunk chunk;
    while (reader->Read(&chunk)) {
    }
    return reader->Finish();
  };
  BudgetCall budget(stub_, busy, 20'000.0);
  wait_until_budget_under_way(stub_, busy);
  for (const bool mesh : {true, false}) {
    const auto given_up = exported(busy, mesh, std::chrono::milliseconds(300));
    EXPECT_EQ(given_up.error_code(), StatusCode::DEADLINE_EXCEEDED) << given_up.error_message();
  }
  ASSERT_TRUE(description_comes_to(
      stub_, busy, [](const ipp::v1::Session& s) { return s.calls_waiting() == 0; }));
  for (const bool mesh : {true, false}) {
    const auto freed = exported(idle, mesh, std::chrono::milliseconds(10'000));
    EXPECT_TRUE(freed.ok()) << freed.error_message();
  }
  std::vector<std::future<grpc::Status>> waiting;
  for (const bool mesh : {true, false}) {
    waiting.push_back(std::async(std::launch::async, exported, busy, mesh, std::nullopt));
  }
  ASSERT_TRUE(description_comes_to(
      stub_, busy, [](const ipp::v1::Session& s) { return s.calls_waiting() == 2; }));
  grpc::ClientContext context;
  ipp::v1::DeleteSessionRequest request;
  request.set_session_id(busy);
  ipp::v1::DeleteSessionResponse deleted;
  ASSERT_TRUE(stub_->DeleteSession(&context, request, &deleted).ok());
  for (auto& export_call : waiting) {
    const auto ended = export_call.get();
    EXPECT_EQ(ended.error_code(), StatusCode::NOT_FOUND) << ended.error_message();
  }
  budget.wait();
}

// Its answer could never be asked for again: a numbered one's can, and it
// plans on (ARequestAskedAgain... shows the answer kept).
TEST_F(PlannerRpcTest, AnUnnumberedCallItsClientGaveUpOnStopsAndMovesNoRoot) {
  const auto session = sensed_lock_step_session("impatient");
  ipp::v1::NextTrajectoryResponse first;
  ASSERT_TRUE(next(session, 30, &first).ok());
  const auto root_moves = stats(session).counters().at("root_moves");
  BudgetCall call(stub_, session, 20'000.0);
  wait_until_budget_under_way(stub_, session);
  call.context.TryCancel();
  call.wait();
  EXPECT_EQ(call.status.error_code(), StatusCode::CANCELLED);
  EXPECT_LT(call.took, std::chrono::seconds(10)) << "not the budget's 20 s";
  // Taken once the call gives the session's lock back.
  const auto after = stats(session).counters();
  EXPECT_EQ(after.at("root_moves"), root_moves);
  EXPECT_EQ(after.at("expansion_budgets_abandoned"), 1u);
  ipp::v1::NextTrajectoryResponse next_one;
  EXPECT_TRUE(next(session, 30, &next_one).ok());
  EXPECT_EQ(stats(session).counters().at("root_moves"), root_moves + 1);
}

TEST_F(PlannerRpcTest, ASessionSpendingABudgetIsNotIdle) {
  service::ServerConfig config;
  config.limits.session_idle_expiry_s = 0.5;
  config.limits.max_budget_cpu_ms = 2000.0;
  serve_with(config);
  const auto session = sensed_lock_step_session("busy");
  BudgetCall call(stub_, session, 2000.0);
  wait_until_budget_under_way(stub_, session);
  // Past the idle expiry since the last call (the wait's), well within the
  // budget's CPU time.
  std::this_thread::sleep_for(std::chrono::milliseconds(1000));
  ipp::v1::CreateSessionRequest again;
  again.set_vehicle_id("busy");
  *again.mutable_bounds() = make_box(-5, -5, 0, 5, 5, 3);
  grpc::ClientContext context;
  ipp::v1::Session replacement;
  const auto status = stub_->CreateSession(&context, again, &replacement);
  EXPECT_EQ(status.error_code(), StatusCode::ALREADY_EXISTS) << status.error_message();
  call.wait();
  EXPECT_TRUE(call.status.ok()) << call.status.error_message();
}

TEST_F(PlannerRpcTest, ThePlannerStartsFromTheNewestFrameNotTheLastToArrive) {
  const auto session = create("reordered", ipp::v1::PLANNING_MODE_LOCK_STEP);
  const Eigen::Vector3d newest(-1.0, -2.5, 1.5);
  sense_as(session, 2, newest, 0.0);
  sense_as(session, 1, {1.0, -2.5, 1.5}, 0.0);
  ipp::v1::NextTrajectoryResponse response;
  ASSERT_TRUE(next(session, 10, &response).ok());
  ASSERT_GT(response.points_size(), 0);
  const auto& start = response.points(0).position_m();
  EXPECT_LT((Eigen::Vector3d(start.x(), start.y(), start.z()) - newest).norm(), 1e-6);
}

TEST_F(PlannerRpcTest, LockStepSegmentsExploreTheRoom) {
  const auto session = sensed_lock_step_session("explorer");
  const auto first_blocks = stats(session).map_blocks();
  const auto ends = fly(session, 8);
  const auto s = stats(session);
  EXPECT_GT(s.map_blocks(), first_blocks);
  EXPECT_GT(s.tree_size(), 20u);
  EXPECT_GT(s.counters().at("expansions"), 40u);
  EXPECT_GT(s.counters().at("expansions") + s.counters().at("gain_refreshes"), 150u);
  EXPECT_GT((ends.back() - Eigen::Vector3d(-1.0, -2.5, 1.5)).norm(), 0.5) << "the vehicle moved";

  const auto t = tree(session);
  ASSERT_GT(t.nodes_size(), 1);
  EXPECT_EQ(t.nodes(0).node_id(), t.root_id());
  std::set<uint64_t> seen{t.root_id()};
  for (int i = 1; i < t.nodes_size(); ++i) {
    EXPECT_TRUE(seen.contains(t.nodes(i).parent_id())) << "parents come first, breadth first";
    seen.insert(t.nodes(i).node_id());
  }
}

// A client whose link dropped before the answer came asks again with the
// same number: the tree must not move a second time.
TEST_F(PlannerRpcTest, ARequestAskedAgainGetsItsAnswerAgainWithoutPlanning) {
  const auto session = sensed_lock_step_session("forgetful");
  ipp::v1::NextTrajectoryResponse first;
  ASSERT_TRUE(next(session, 30, &first, 1).ok());
  const std::string tree_after_first = tree(session).SerializeAsString();
  const auto expansions = stats(session).counters().at("expansions");
  ipp::v1::NextTrajectoryResponse again;
  ASSERT_TRUE(next(session, 30, &again, 1).ok());
  EXPECT_EQ(again.SerializeAsString(), first.SerializeAsString());
  EXPECT_EQ(tree(session).SerializeAsString(), tree_after_first) << "nothing planned";
  const auto counters = stats(session).counters();
  EXPECT_EQ(counters.at("expansions"), expansions);
  EXPECT_EQ(counters.at("trajectory_answers_repeated"), 1u);

  ipp::v1::NextTrajectoryResponse second;
  ASSERT_TRUE(next(session, 30, &second, 2).ok());
  EXPECT_GT(stats(session).counters().at("expansions"), expansions);
  const std::string tree_after_second = tree(session).SerializeAsString();
  const auto stale = next(session, 30, &again, 1);
  EXPECT_EQ(stale.error_code(), StatusCode::FAILED_PRECONDITION);
  EXPECT_EQ(stale.error_message().rfind("request_number: 1 is below", 0), 0u)
      << stale.error_message();
  EXPECT_EQ(tree(session).SerializeAsString(), tree_after_second) << "a refused request";
  ASSERT_TRUE(next(session, 30, &again, 0).ok()) << "unnumbered requests always plan";
  EXPECT_EQ(stats(session).counters().at("trajectory_answers_repeated"), 1u);
}

TEST_F(PlannerRpcTest, SameSeedSameLockStepRun) {
  const auto a = fly(create("twin-a", ipp::v1::PLANNING_MODE_LOCK_STEP, 9), 4);
  sequence_ = 0;
  const auto b = fly(create("twin-b", ipp::v1::PLANNING_MODE_LOCK_STEP, 9), 4);
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) EXPECT_EQ(a[i], b[i]) << i;
}

TEST_F(PlannerRpcTest, RealTimeTreesGrowBetweenRequests) {
  const auto session = create("realtime", ipp::v1::PLANNING_MODE_REAL_TIME);
  sense(session, {-1.0, -2.5, 1.5}, 0.0);
  std::size_t size = 0;
  for (int i = 0; i < 100 && size < 10; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    size = tree(session).nodes_size();
  }
  EXPECT_GE(size, 10u) << "the worker grew the tree with no request";
  ipp::v1::NextTrajectoryResponse response;
  EXPECT_EQ(next(session, 10, &response).error_code(), StatusCode::INVALID_ARGUMENT)
      << "real-time requests carry no budget";
  const auto status = next(session, std::nullopt, &response);
  ASSERT_TRUE(status.ok()) << status.error_message();
  EXPECT_GT(response.points_size(), 0);
}

TEST_F(PlannerRpcTest, ATreeLargerThanTheServerAllowsIsRefusedAtCreationAndOneWithinFits) {
  service::ServerConfig config;
  config.limits.max_message_bytes = 16 * 1024;
  // Within it (check_limits_agree): 160 nodes of up to 96 bytes.
  config.limits.max_tree_nodes = 160;
  config.limits.max_trajectory_points = 160;
  config.limits.max_image_pixels = 60 * 60;
  config.limits.file_chunk_bytes = 8 * 1024;
  config.limits.max_query_points = 500;
  config.limits.max_budget_expansions = 500;
  serve_with(config);
  // Frames small enough for the messages.
  const auto small = test_camera(40, 30);
  ipp::v1::CreateSessionRequest request;
  request.set_vehicle_id("big-tree");
  request.set_preset("exploration");
  request.set_config_yaml("planner: {collision_radius_m: 0.4, clearing_radius_m: 1.0}");
  *request.mutable_bounds() = make_box(-5, -5, 0, 5, 5, 3);
  *request.mutable_camera() = camera_model(small);
  ipp::v1::Session session;
  {
    grpc::ClientContext context;
    const auto refused = stub_->CreateSession(&context, request, &session);
    EXPECT_EQ(refused.error_code(), StatusCode::RESOURCE_EXHAUSTED);
    EXPECT_EQ(refused.error_message(),
              "config.planner.max_tree_nodes: exceeds the server limit of 160 (max_tree_nodes)");
  }
  request.set_config_yaml(
      "planner: {collision_radius_m: 0.4, clearing_radius_m: 1.0, max_tree_nodes: 160, "
      "min_nodes_to_finish: 100}");
  {
    grpc::ClientContext context;
    ASSERT_TRUE(stub_->CreateSession(&context, request, &session).ok());
  }
  const Eigen::Vector3d position(-1.0, -2.5, 1.5);
  {
    grpc::ClientContext context;
    ipp::v1::FrameAck ack;
    const auto frame = sensor_frame(session.session_id(), 1,
                                    scene_.render(small, look_at(position, {0, -2.5, 1.5})));
    ASSERT_TRUE(stub_->IntegrateFrame(&context, frame, &ack).ok());
  }
  ipp::v1::GetTreeRequest tree_request;
  tree_request.set_session_id(session.session_id());
  std::size_t largest = 0;
  for (int step = 0; step < 10; ++step) {
    ipp::v1::NextTrajectoryResponse response;
    ASSERT_TRUE(next(session.session_id(), 400, &response).ok());
    grpc::ClientContext context;
    ipp::v1::GetTreeResponse tree;
    const auto status = stub_->GetTree(&context, tree_request, &tree);
    ASSERT_TRUE(status.ok()) << status.error_message();
    largest = std::max<std::size_t>(largest, tree.nodes_size());
  }
  EXPECT_GE(largest, 150u) << "the tree filled up to its limit";
}

TEST(TreeMessages, ANodeTakesAtMostItsBoundOnTheWire) {
  ipp::v1::GetTreeResponse one;
  auto* node = one.add_nodes();
  node->set_node_id(UINT64_MAX);
  node->set_parent_id(UINT64_MAX);
  node->mutable_position_m()->set_x(-1e6);
  node->mutable_position_m()->set_y(-1e6);
  node->mutable_position_m()->set_z(-1e6);
  node->set_yaw_rad(-3.1);
  node->set_gain(1e9);
  node->set_cost(1e9);
  node->set_value(1e9);
  EXPECT_LE(one.ByteSizeLong(), service::kMaxTreeNodeBytes);
}

}  // namespace
}  // namespace ipp::testing
