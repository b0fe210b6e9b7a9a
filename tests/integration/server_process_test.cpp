// ipp-server and the ipp CLI as a user runs them.
#include <grpcpp/create_channel.h>
#include <gtest/gtest.h>
#include <signal.h>

#include <fstream>
#include <nlohmann/json.hpp>
#include <regex>
#include <sstream>

#include "grpc/health/v1/health.grpc.pb.h"
#include "integration/child_process.h"
#include "integration/sensor_frames.h"
#include "integration/server_process.h"
#include "ipp/v1/planner_service.grpc.pb.h"
#include "support/analytic_scene.h"
#include "support/temp_file.h"

namespace ipp::testing {
namespace {

using namespace std::chrono_literals;
using HealthStatus = grpc::health::v1::HealthCheckResponse;

CommandResult cli(const ServerProcess& server, std::vector<std::string> args) {
  args.insert(args.begin(), {kCli, "--server", server.address()});
  return run_command(args);
}

std::optional<HealthStatus::ServingStatus> health(const std::string& address) {
  auto stub = grpc::health::v1::Health::NewStub(
      grpc::CreateChannel(address, grpc::InsecureChannelCredentials()));
  grpc::ClientContext context;
  context.set_deadline(std::chrono::system_clock::now() + 2s);
  HealthStatus response;
  if (!stub->Check(&context, {}, &response).ok()) return std::nullopt;
  return response.status();
}

std::string json_string_field(const std::string& json, const std::string& key) {
  std::smatch match;
  std::regex_search(json, match, std::regex("\"" + key + "\": \"([^\"]*)\""));
  return match.size() > 1 ? match[1].str() : "";
}

TEST(ServerProcess, ReportsItsPortAndServesHealthToTheCli) {
  ServerProcess server;
  const auto result = cli(server, {"health"});
  EXPECT_EQ(result.exit_code, 0) << result.err;
  EXPECT_NE(result.out.find("SERVING"), std::string::npos);
  const auto service = cli(server, {"health", "--service", "ipp.v1.PlannerService", "--json"});
  EXPECT_EQ(service.exit_code, 0);
  EXPECT_NE(service.out.find("\"status\": \"SERVING\""), std::string::npos) << service.out;
}

TEST(ServerProcess, CliManagesSessions) {
  ServerProcess server;
  const auto created =
      cli(server, {"session", "create", "--vehicle", "mav-7", "--bounds", "-5,-5,0,5,5,3",
                   "--preset", "exploration", "--seed", "3", "--json"});
  ASSERT_EQ(created.exit_code, 0) << created.err;
  const std::string id = json_string_field(created.out, "session_id");
  ASSERT_FALSE(id.empty()) << created.out;
  EXPECT_EQ(json_string_field(created.out, "gain"), "GAIN_KIND_UNKNOWN_VOLUME");

  const auto got = cli(server, {"session", "get", id});
  EXPECT_EQ(got.exit_code, 0);
  EXPECT_NE(got.out.find("mav-7"), std::string::npos);
  EXPECT_NE(got.out.find("exploration"), std::string::npos);

  const auto listed = cli(server, {"session", "list"});
  EXPECT_NE(listed.out.find(id), std::string::npos);

  EXPECT_EQ(cli(server, {"session", "delete", id}).exit_code, 0);
  EXPECT_NE(cli(server, {"session", "list"}).out.find("no sessions"), std::string::npos);
}

TEST(ServerProcess, CliReadsTheMapBack) {
  ServerProcess server;
  const auto camera = test_camera();
  const auto created = cli(server, {"session", "create", "--vehicle", "mapper", "--bounds",
                                    "-6,-6,-1,6,6,4", "--image-size", "160,120", "--json"});
  ASSERT_EQ(created.exit_code, 0) << created.err;
  const std::string id = json_string_field(created.out, "session_id");
  auto stub = ipp::v1::PlannerService::NewStub(
      grpc::CreateChannel(server.address(), grpc::InsecureChannelCredentials()));
  const auto scene = room_scene();
  uint64_t sequence = 0;
  for (const auto& pose : room_viewpoints(6)) {
    grpc::ClientContext context;
    ipp::v1::FrameAck ack;
    ASSERT_TRUE(stub->IntegrateFrame(&context,
                                     sensor_frame(id, ++sequence, scene.render(camera, pose)), &ack)
                    .ok());
  }
  const auto stats = cli(server, {"map", "stats", id});
  EXPECT_EQ(stats.exit_code, 0) << stats.err;
  EXPECT_NE(stats.out.find("6 integrated"), std::string::npos) << stats.out;
  EXPECT_NE(stats.out.find("tsdf_integration"), std::string::npos);

  const auto query = cli(server, {"map", "query", id, "--point", "0,0,2", "--point", "0,0,-0.05"});
  EXPECT_EQ(query.exit_code, 0) << query.err;
  EXPECT_NE(query.out.find("FREE"), std::string::npos) << query.out;
  EXPECT_NE(query.out.find("OCCUPIED"), std::string::npos);
  for (const char* point : {"0,0", "0,0,2,1"}) {
    const auto malformed = cli(server, {"map", "query", id, "--point", "0,0,2", "--point", point});
    EXPECT_NE(malformed.exit_code, 0) << point;
    EXPECT_NE(malformed.err.find("--point: takes x,y,z"), std::string::npos) << malformed.err;
  }

  const TempFile mesh_file("ipp_cli_mesh_" + std::to_string(getpid()) + ".ply");
  const std::string& mesh_path = mesh_file.path();
  const auto mesh = cli(server, {"map", "mesh", id, "--out", mesh_path});
  EXPECT_EQ(mesh.exit_code, 0) << mesh.err;
  std::ifstream ply(mesh_path, std::ios::binary);
  std::string magic;
  std::getline(ply, magic);
  EXPECT_EQ(magic, "ply");

  // A path JSON must escape, reported as scripts read it.
  const TempFile bt_file("ipp_cli_\"map\"_" + std::to_string(getpid()) + ".bt");
  const std::string& bt_path = bt_file.path();
  const auto octomap = cli(server, {"map", "octomap", id, "--out", bt_path, "--json"});
  EXPECT_EQ(octomap.exit_code, 0) << octomap.err;
  const auto reported = nlohmann::json::parse(octomap.out, nullptr, /*allow_exceptions=*/false);
  ASSERT_TRUE(reported.is_object()) << octomap.out;
  EXPECT_EQ(reported.value("path", ""), bt_path);
  EXPECT_GT(reported.value("bytes", 0), 0);
  std::ifstream bt(bt_path, std::ios::binary);
  std::string bt_header;
  std::getline(bt, bt_header);
  EXPECT_NE(bt_header.find("# Octomap OcTree binary file"), std::string::npos) << bt_header;
}

TEST(ServerProcess, CliReportsServerErrorsAndExitsNonZero) {
  ServerProcess server;
  const auto bad = cli(server, {"session", "create", "--vehicle", "v", "--bounds", "0,0,0,-1,1,1"});
  EXPECT_NE(bad.exit_code, 0);
  EXPECT_NE(bad.err.find("INVALID_ARGUMENT"), std::string::npos) << bad.err;
  EXPECT_NE(bad.err.find("bounds"), std::string::npos);

  const auto missing = cli(server, {"session", "get", "s-0000000000000000"});
  EXPECT_NE(missing.exit_code, 0);
  EXPECT_NE(missing.err.find("NOT_FOUND"), std::string::npos);

  const auto usage = cli(server, {"session", "create", "--vehicle", "v"});
  EXPECT_NE(usage.exit_code, 0);
  EXPECT_NE(usage.err.find("--bounds"), std::string::npos) << usage.err;
}

TEST(ServerProcess, CliFailsClearlyWhenNoServerListens) {
  const auto result = run_command({kCli, "--server", "127.0.0.1:1", "--timeout-s", "1", "health"});
  EXPECT_NE(result.exit_code, 0);
  EXPECT_NE(result.err.find("UNAVAILABLE"), std::string::npos) << result.err;
}

// The subcommands a command's help lists, from its "Subcommands:" section.
std::vector<std::string> subcommands_in(const std::string& help) {
  std::vector<std::string> names;
  const auto section = help.find("\nSubcommands:\n");
  if (section == std::string::npos) return names;
  std::istringstream lines(help.substr(section + 14));
  const std::regex entry(R"(^  ([a-z][a-z-]*)\s)");
  for (std::string line; std::getline(lines, line) && !line.empty();) {
    std::smatch match;
    if (std::regex_search(line, match, entry)) names.push_back(match[1]);
  }
  return names;
}

// Every command the CLI has, found by walking the subcommands each help
// lists, so that a new one is covered as it comes.
TEST(ServerProcess, EveryCommandHasHelp) {
  std::vector<std::vector<std::string>> pending{{}};
  std::size_t helped = 0;
  while (!pending.empty()) {
    const std::vector<std::string> command = pending.back();
    pending.pop_back();
    std::vector<std::string> args{kCli};
    args.insert(args.end(), command.begin(), command.end());
    args.push_back("--help");
    const auto result = run_command(args);
    const std::string name = command.empty() ? "ipp" : command.back();
    EXPECT_EQ(result.exit_code, 0) << name;
    EXPECT_NE(result.out.find("Usage"), std::string::npos) << name;
    ++helped;
    for (const auto& sub : subcommands_in(result.out)) {
      auto deeper = command;
      deeper.push_back(sub);
      pending.push_back(deeper);
    }
  }
  // ipp, health, session and its 4, map and its 4, mission and its 2,
  // world and its 1: at least.
  EXPECT_GE(helped, 17u);
  EXPECT_EQ(run_command({kServer, "--help"}).exit_code, 0);
}

TEST(ServerProcess, DrainsOnSigtermThenExits) {
  ServerProcess server("drain_period_s: 1.5\nshutdown_deadline_s: 2\n");
  ASSERT_EQ(health(server.address()), HealthStatus::SERVING);
  server.process().send_signal(SIGTERM);
  ASSERT_TRUE(server.process().wait_for_stderr_line("draining", 5s));
  EXPECT_EQ(health(server.address()), HealthStatus::NOT_SERVING);
  EXPECT_EQ(server.process().wait_for_exit(10s), 0);
}

TEST(ServerProcess, SigintAlsoStopsCleanly) {
  ServerProcess server;
  server.process().send_signal(SIGINT);
  EXPECT_EQ(server.process().wait_for_exit(10s), 0);
}

TEST(ServerProcess, SighupWithoutATokensFileIsLoggedAndChangesNothing) {
  ServerProcess server;
  server.process().send_signal(SIGHUP);
  ASSERT_TRUE(server.process().wait_for_stderr_line("no auth.tokens_file to reload", 10s));
  EXPECT_EQ(health(server.address()), HealthStatus::SERVING);
  EXPECT_EQ(run_command({kCli, "--server", server.address(), "session", "list"}).exit_code, 0);
}

TEST(ServerProcess, BadSettingsExitNonZeroWithTheReason) {
  const auto bad_address = run_command({kServer, "--listen", "nowhere"});
  EXPECT_EQ(bad_address.exit_code, 1);
  EXPECT_NE(bad_address.err.find("not HOST:PORT"), std::string::npos) << bad_address.err;

  const TempFile file("ipp_bad_server_" + std::to_string(getpid()) + ".yaml");
  const std::string& path = file.path();
  std::ofstream(path) << "limits: {max_sessions: -2}\n";
  const auto bad_config = run_command({kServer, "--config", path});
  EXPECT_EQ(bad_config.exit_code, 1);
  EXPECT_NE(bad_config.err.find("limits.max_sessions"), std::string::npos) << bad_config.err;

  // With logging off as well.
  std::ofstream(path) << "log_level: \"off\"\nlimits: {max_message_bytes: 16777216}\n";
  const auto unlogged = run_command({kServer, "--config", path});
  EXPECT_EQ(unlogged.exit_code, 1);
  EXPECT_NE(unlogged.err.find("limits.max_image_pixels"), std::string::npos) << unlogged.err;
}

TEST(ServerProcess, CheckConfigJudgesTheSettingsWithoutServing) {
  // The port of a running server: a check that tried to bind it would fail.
  ServerProcess running;
  const TempFile first("ipp_checked_server_" + std::to_string(getpid()) + ".yaml");
  const std::string& path = first.path();
  std::ofstream(path) << "log_level: warn\nlimits: {max_sessions: 3}\n";
  const auto valid =
      run_command({kServer, "--check-config", "--config", path, "--listen", running.address()});
  EXPECT_EQ(valid.exit_code, 0) << valid.err;
  EXPECT_NE(valid.out.find("settings valid: listen " + running.address() + ", up to 3 sessions"),
            std::string::npos)
      << valid.out;

  const auto bad_listen = run_command({kServer, "--check-config", "--listen", "nowhere"});
  EXPECT_EQ(bad_listen.exit_code, 1);
  EXPECT_NE(bad_listen.err.find("not HOST:PORT"), std::string::npos) << bad_listen.err;

  // A second file sets its keys over the first's and leaves the others.
  const TempFile second("ipp_checked_server_" + std::to_string(getpid()) + ".over.yaml");
  const std::string& over = second.path();
  std::ofstream(over) << "limits: {max_sessions: 5}\n";
  const auto layered = run_command({kServer, "--check-config", "--config", path, "--config", over,
                                    "--listen", running.address()});
  EXPECT_EQ(layered.exit_code, 0) << layered.err;
  EXPECT_NE(layered.out.find("up to 5 sessions"), std::string::npos) << layered.out;

  // Limits are judged together once every file is read: the first file's
  // smaller messages need the second's smaller frames and queries.
  std::ofstream(path) << "limits: {max_message_bytes: 16777216}\n";
  std::ofstream(over) << "limits: {max_image_pixels: 4000000, max_query_points: 500000}\n";
  const auto agreeing = run_command({kServer, "--check-config", "--config", path, "--config", over,
                                     "--listen", running.address()});
  EXPECT_EQ(agreeing.exit_code, 0) << agreeing.err;
  const auto disagreeing = run_command({kServer, "--check-config", "--config", path});
  EXPECT_EQ(disagreeing.exit_code, 1);
  EXPECT_NE(disagreeing.err.find("limits.max_image_pixels: frames of as many pixels"),
            std::string::npos)
      << disagreeing.err;

  std::ofstream(path) << "limits: {max_sesions: 3}\n";
  const auto bad_key = run_command({kServer, "--check-config", "--config", path});
  EXPECT_EQ(bad_key.exit_code, 1);
  EXPECT_NE(bad_key.err.find("limits.max_sesions: unknown key"), std::string::npos) << bad_key.err;
}

}  // namespace
}  // namespace ipp::testing
