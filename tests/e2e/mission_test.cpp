// End to end: `ipp mission run` and `ipp mission series` fly the MuJoCo
// vehicle (real OSMesa rendering) against a real ipp-server over gRPC.
#include <gtest/gtest.h>
#include <octomap/OcTree.h>

#include <array>
#include <atomic>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <thread>

#include "integration/child_process.h"
#include "integration/link_cutter.h"
#include "integration/server_process.h"

namespace ipp::testing {
namespace {

namespace fs = std::filesystem;
using namespace std::chrono_literals;

const std::string kMission = std::string(IPP_E2E_DIR) + "/missions/two_rooms.yaml";

std::string read_text(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

fs::path fresh_dir(const std::string& name) {
  const fs::path dir = fs::path(::testing::TempDir()) / ("ipp_e2e_" + name);
  fs::remove_all(dir);
  return dir;
}

CommandResult mission(std::vector<std::string> args) {
  args.insert(args.begin(), {kCli, "mission"});
  return run_command(args, 600s);
}

// Rows of a CSV file as maps from column name to text.
std::vector<std::map<std::string, std::string>> read_csv(const fs::path& path,
                                                         std::string* header = nullptr) {
  std::istringstream in(read_text(path));
  std::string line;
  std::getline(in, line);
  if (header != nullptr) *header = line;
  std::vector<std::string> columns;
  std::stringstream names(line);
  for (std::string name; std::getline(names, name, ',');) columns.push_back(name);
  std::vector<std::map<std::string, std::string>> rows;
  while (std::getline(in, line)) {
    std::stringstream cells(line);
    std::map<std::string, std::string> row;
    std::string cell;
    for (const auto& column : columns) {
      std::getline(cells, cell, ',');
      row[column] = cell;
    }
    rows.push_back(row);
  }
  return rows;
}

// The test mission with one piece of its text replaced, written to a
// directory of its own under the test's temporary one (not the source
// tree, which may be read-only or shared), with its scene's path made
// absolute since paths in a mission are relative to its file; removed with
// this.
class MissionVariant {
 public:
  MissionVariant(const std::string& name, const std::string& from, const std::string& to)
      : path_(fresh_dir("variant_" + name) / (name + ".yaml")) {
    std::string text = read_text(kMission);
    const std::string scene = "scene: ../worlds/";
    text.replace(text.find(scene), scene.size(),
                 "scene: " + (fs::path(IPP_E2E_DIR) / "worlds").string() + "/");
    text.replace(text.find(from), from.size(), to);
    fs::create_directories(path_.parent_path());
    std::ofstream(path_) << text;
  }
  MissionVariant(const MissionVariant&) = delete;
  MissionVariant& operator=(const MissionVariant&) = delete;
  ~MissionVariant() { fs::remove_all(path_.parent_path()); }
  std::string path() const { return path_.string(); }

 private:
  fs::path path_;
};

// Until a running mission has written `count` rows of metrics.
void wait_for_evaluations(const fs::path& metrics_csv, std::size_t count) {
  const auto give_up = std::chrono::steady_clock::now() + 300s;
  while (read_csv(metrics_csv).size() < count && std::chrono::steady_clock::now() < give_up) {
    std::this_thread::sleep_for(50ms);
  }
}

bool is_png(const fs::path& path) {
  const std::string bytes = read_text(path);
  return bytes.size() > 1000 && bytes.compare(0, 8, "\x89PNG\r\n\x1a\n") == 0;
}

TEST(MissionRun, ExploresNeverCollidesAndWritesEveryOutput) {
  const fs::path out = fresh_dir("run");
  const auto result = mission({"run", kMission, "--out", out.string(), "--quiet"});
  ASSERT_EQ(result.exit_code, 0) << result.out << result.err;
  EXPECT_NE(result.out.find("results in " + out.string()), std::string::npos) << result.out;

  const auto summary = nlohmann::json::parse(read_text(out / "summary.json"));
  EXPECT_FALSE(summary["collided"].get<bool>());
  EXPECT_NEAR(summary["sim_time_s"].get<double>(), 60.0, 0.1);
  EXPECT_EQ(summary["plots"], "ok");
  EXPECT_GT(summary["ground_truth"]["surface_points"].get<int>(), 1000);

  std::string header;
  const auto metrics = read_csv(out / "metrics.csv", &header);
  EXPECT_EQ(header,
            "sim_time_s,wall_time_s,explored_ratio,surface_coverage,mean_error_m,rmse_m,"
            "distance_m,tree_size");
  ASSERT_GE(metrics.size(), 12u);
  const double first = std::stod(metrics.front().at("explored_ratio"));
  const double last = std::stod(metrics.back().at("explored_ratio"));
  EXPECT_GT(last, first + 0.3) << "exploration must make progress";
  EXPECT_GT(last, 0.6);
  EXPECT_GT(std::stod(metrics.back().at("surface_coverage")), 0.5);
  EXPECT_LT(std::stod(metrics.back().at("mean_error_m")), 0.15);
  EXPECT_GT(std::stod(metrics.back().at("distance_m")), 5.0);
  EXPECT_NEAR(summary["explored_ratio"].get<double>(), last, 1e-6);

  const auto trajectory = read_csv(out / "trajectory.csv", &header);
  EXPECT_EQ(header, "sim_time_s,x_m,y_m,z_m,yaw_rad,vx_mps,vy_mps,vz_mps,segment");
  EXPECT_GT(trajectory.size(), 1000u);
  for (const auto& row : trajectory) {
    ASSERT_LE(std::hypot(std::stod(row.at("vx_mps")), std::stod(row.at("vy_mps")),
                         std::stod(row.at("vz_mps"))),
              1.0 + 1e-3);
  }

  // Every tick's tree: as many nodes as metrics.csv counted (none before the
  // planner has its first frame), one root, every parent a node of the tick.
  const auto tree_rows = read_csv(out / "tree.csv", &header);
  EXPECT_EQ(header, "sim_time_s,node_id,parent_id,x_m,y_m,z_m,yaw_rad,gain,cost,value");
  std::map<std::string, std::map<std::string, std::string>> parents_by_tick;
  for (const auto& row : tree_rows) {
    parents_by_tick[row.at("sim_time_s")][row.at("node_id")] = row.at("parent_id");
  }
  for (const auto& row : metrics) {
    const auto& parents = parents_by_tick[row.at("sim_time_s")];
    EXPECT_EQ(parents.size(), std::stoul(row.at("tree_size"))) << row.at("sim_time_s");
    if (parents.empty()) continue;
    int roots = 0;
    for (const auto& [node, parent] : parents) {
      if (parent == "0") {
        ++roots;
      } else {
        EXPECT_TRUE(parents.contains(parent)) << node << " at " << row.at("sim_time_s");
      }
    }
    EXPECT_EQ(roots, 1) << row.at("sim_time_s");
  }
  EXPECT_EQ(parents_by_tick.size(), metrics.size()) << "a tick in tree.csv missing in metrics.csv";
  EXPECT_GT(std::stoul(metrics.back().at("tree_size")), 10u);

  const std::string ply = read_text(out / "mesh.ply");
  EXPECT_EQ(ply.rfind("ply\nformat binary_little_endian 1.0\n", 0), 0u);
  EXPECT_NE(ply.find("end_header\n"), std::string::npos);
  // The surface error cloud holds every ground-truth surface point, and its
  // errors are those the summary reports.
  const std::string cloud = read_text(out / "surface_error.ply");
  const std::string end_of_header = "end_header\n";
  const std::size_t header_end = cloud.find(end_of_header);
  ASSERT_NE(header_end, std::string::npos);
  const std::size_t body = header_end + end_of_header.size();
  const auto points = summary["ground_truth"]["surface_points"].get<std::size_t>();
  EXPECT_NE(cloud.find("element vertex " + std::to_string(points) + "\n"), std::string::npos);
  constexpr std::size_t kVertexBytes = 3 * 4 + 3 + 4;
  ASSERT_EQ(cloud.size() - body, points * kVertexBytes);
  std::size_t covered = 0;
  double error_sum = 0.0;
  for (std::size_t i = 0; i < points; ++i) {
    float error = 0.0f;
    std::memcpy(&error, cloud.data() + body + i * kVertexBytes + 15, sizeof(error));
    if (error < 0.0f) continue;
    ++covered;
    error_sum += error;
  }
  EXPECT_NEAR(static_cast<double>(covered) / points, summary["surface_coverage"].get<double>(),
              1e-9);
  EXPECT_NEAR(error_sum / covered, summary["mean_error_m"].get<double>(), 1e-6);
  octomap::OcTree tree(0.1);
  std::ifstream bt(out / "map.bt", std::ios::binary);
  ASSERT_TRUE(tree.readBinary(bt));
  EXPECT_GT(tree.getNumLeafNodes(), 1000u);
  for (const char* plot : {"exploration.png", "error.png", "path.png"}) {
    EXPECT_TRUE(is_png(out / plot)) << plot;
  }
  EXPECT_TRUE(fs::exists(out / "top_view.csv"));
}

TEST(MissionRun, TheSameSeedFliesTheSameTrajectory) {
  const auto fly = [](const std::string& name, const std::string& seed) {
    const fs::path out = fresh_dir(name);
    const auto result = mission(
        {"run", kMission, "--out", out.string(), "--quiet", "--duration-s", "20", "--seed", seed});
    EXPECT_EQ(result.exit_code, 0) << result.out << result.err;
    return read_text(out / "trajectory.csv");
  };
  const std::string first = fly("seed_a", "3");
  const std::string again = fly("seed_b", "3");
  const std::string other = fly("seed_c", "4");
  EXPECT_GT(first.size(), 1000u);
  EXPECT_EQ(first, again);
  EXPECT_NE(first, other) << "the seed must matter";
}

TEST(MissionRun, FliesAgainstARemoteServerAndCleansUp) {
  ServerProcess server;
  const fs::path out = fresh_dir("remote");
  // Logs of an earlier local run, which would pass for this one's.
  fs::create_directories(out);
  for (const char* log : {"server.log", "plots.log"}) std::ofstream(out / log) << "earlier";
  const auto result = mission({"run", kMission, "--out", out.string(), "--quiet", "--duration-s",
                               "8", "--server", server.address()});
  ASSERT_EQ(result.exit_code, 0) << result.out << result.err;
  const auto summary = nlohmann::json::parse(read_text(out / "summary.json"));
  EXPECT_EQ(summary["server"], server.address());
  EXPECT_FALSE(fs::exists(out / "server.log")) << "no local server was started";
  EXPECT_FALSE(fs::exists(out / "plots.log")) << "the plots were made";
  const auto sessions = run_command({kCli, "--server", server.address(), "session", "list"});
  EXPECT_EQ(sessions.exit_code, 0);
  EXPECT_EQ(sessions.out.find("s-"), std::string::npos) << "the session was deleted";
}

TEST(MissionRun, KeepsItsBudgetsAndQueriesWithinTheServersLimits) {
  // Two seconds of a segment at 30 expansions a second ask for more, and
  // the ground truth has far more points than one query may hold.
  ServerProcess server(
      "drain_period_s: 0\nlimits: {max_budget_expansions: 10, max_query_points: 2000}\n");
  const fs::path out = fresh_dir("small_budget");
  const auto result = mission({"run", kMission, "--out", out.string(), "--quiet", "--duration-s",
                               "8", "--server", server.address()});
  ASSERT_EQ(result.exit_code, 0) << result.out << result.err;
  const auto summary = nlohmann::json::parse(read_text(out / "summary.json"));
  EXPECT_TRUE(summary["failure"].is_null()) << summary["failure"];
  int segments = 0;
  for (const auto& [reason, count] : summary["segments"].items()) segments += count.get<int>();
  EXPECT_GT(segments, 0);
  EXPECT_LE(summary["planner_stats"]["counters"]["expansions"].get<int>(), 10 * segments);
}

// A radio link that keeps dropping: the mission rides the outages out and,
// lock-step, flies exactly what it flies over a sound link.
TEST(MissionRun, ALinkThatKeepsDroppingFliesTheSameMission) {
  ServerProcess server;
  const auto fly = [&](const std::string& name, const std::string& address) {
    const fs::path out = fresh_dir(name);
    // Long enough for several drops on an idle machine (wall/sim near 0.1).
    const auto result = mission({"run", kMission, "--out", out.string(), "--quiet", "--duration-s",
                                 "40", "--seed", "3", "--server", address});
    EXPECT_EQ(result.exit_code, 0) << result.out << result.err;
    return out;
  };
  const fs::path sound = fly("link_sound", server.address());
  LinkCutter cutter(server.address());
  std::atomic<bool> landed = false;
  std::jthread drops([&] {
    while (!landed) {
      std::this_thread::sleep_for(400ms);
      cutter.cut();
    }
  });
  const fs::path dropping = fly("link_dropping", cutter.address());
  landed = true;
  drops.join();

  EXPECT_GE(cutter.connections_cut(), 2);
  const auto summary = nlohmann::json::parse(read_text(dropping / "summary.json"));
  EXPECT_GE(summary["link_recoveries"].get<int>(), 1);
  EXPECT_TRUE(summary["failure"].is_null()) << summary["failure"];
  EXPECT_EQ(summary["planner_stats"]["frames_integrated"], summary["frames_sent"])
      << "each frame once";
  const std::string trajectory = read_text(sound / "trajectory.csv");
  EXPECT_GT(trajectory.size(), 1000u);
  EXPECT_EQ(read_text(dropping / "trajectory.csv"), trajectory);
  auto measured = read_csv(dropping / "metrics.csv");
  auto expected = read_csv(sound / "metrics.csv");
  for (auto* rows : {&measured, &expected}) {
    for (auto& row : *rows) row.erase("wall_time_s");
  }
  EXPECT_EQ(measured, expected);
}

TEST(MissionRun, AServerLostMidwayLeavesWhatWasFlownAndMeasured) {
  auto server = std::make_unique<ServerProcess>();
  const fs::path out = fresh_dir("server_lost");
  fs::create_directories(out);
  // An earlier run's map must not pass for this one's.
  std::ofstream(out / "mesh.ply") << "from an earlier run";
  CommandResult result;
  std::thread flight([&] {
    result = mission({"run", kMission, "--out", out.string(), "--quiet", "--duration-s", "600",
                      "--server", server->address(), "--reconnect-s", "2"});
  });
  wait_for_evaluations(out / "metrics.csv", 2);
  server->process().send_signal(SIGKILL);
  flight.join();

  EXPECT_NE(result.exit_code, 0);
  EXPECT_NE(result.err.find("the mission failed"), std::string::npos) << result.err;
  EXPECT_NE(result.out.find("FAILED at t = "), std::string::npos) << result.out;
  const auto summary = nlohmann::json::parse(read_text(out / "summary.json"));
  ASSERT_TRUE(summary["failure"].is_string()) << summary.dump(2);
  const double flown_s = summary["sim_time_s"].get<double>();
  EXPECT_GT(flown_s, 5.0);
  EXPECT_LT(flown_s, 600.0);
  const auto trajectory = read_csv(out / "trajectory.csv");
  ASSERT_GT(trajectory.size(), 10u);
  EXPECT_NEAR(std::stod(trajectory.back().at("sim_time_s")), flown_s, 0.1);
  EXPECT_GE(read_csv(out / "metrics.csv").size(), 2u);
  EXPECT_TRUE(fs::exists(out / "top_view.csv"));
  EXPECT_TRUE(summary["planner_stats"].is_null()) << "the server was gone before its figures";
  EXPECT_FALSE(fs::exists(out / "mesh.ply")) << "nor its mesh";
}

TEST(MissionRun, ACtrlCStopsTheMissionAndKeepsItsResults) {
  const fs::path out = fresh_dir("interrupted");
  ChildProcess cli(
      {kCli, "mission", "run", kMission, "--out", out.string(), "--quiet", "--duration-s", "600"});
  wait_for_evaluations(out / "metrics.csv", 2);
  cli.signal_group(SIGINT);
  EXPECT_EQ(cli.wait_for_exit(120s), 1);
  const auto summary = nlohmann::json::parse(read_text(out / "summary.json"));
  EXPECT_EQ(summary["failure"], "interrupted by SIGINT");
  EXPECT_LT(summary["sim_time_s"].get<double>(), 600.0);
  EXPECT_GT(read_csv(out / "trajectory.csv").size(), 10u);
  // The local server stayed up until the mission had what it needed.
  EXPECT_GT(summary["planner_stats"]["frames_integrated"].get<int>(), 0);
  EXPECT_GT(fs::file_size(out / "mesh.ply"), 1000u);
}

// A terminal's Ctrl-C signals the whole process group: one while the plots
// are made must not kill python with them half made.
TEST(MissionRun, ACtrlCWhileThePlotsAreMadeLeavesThemWhole) {
  const fs::path out = fresh_dir("interrupted_plots");
  ChildProcess cli(
      {kCli, "mission", "run", kMission, "--out", out.string(), "--quiet", "--duration-s", "8"});
  // Written just before python starts, which takes a second to load
  // matplotlib.
  const auto give_up = std::chrono::steady_clock::now() + 300s;
  while (!fs::exists(out / ".plot_mission.py") && std::chrono::steady_clock::now() < give_up) {
    std::this_thread::sleep_for(1ms);
  }
  std::this_thread::sleep_for(300ms);
  cli.signal_group(SIGINT);
  EXPECT_EQ(cli.wait_for_exit(120s), 0) << "the mission had ended";
  for (const char* plot : {"exploration.png", "error.png", "path.png"}) {
    EXPECT_TRUE(is_png(out / plot)) << plot;
  }
  EXPECT_FALSE(fs::exists(out / "plots.log"));
}

TEST(MissionRun, AFrameTheServerRefusesEndsTheMissionWithTheMapSoFar) {
  // Room for the first seconds' map only.
  ServerProcess server("drain_period_s: 0\nlimits:\n  max_map_blocks: 300\n");
  const fs::path out = fresh_dir("refused");
  const auto result =
      mission({"run", kMission, "--out", out.string(), "--quiet", "--server", server.address()});
  EXPECT_NE(result.exit_code, 0);
  EXPECT_NE(result.err.find("max_map_blocks"), std::string::npos) << result.err;
  const auto summary = nlohmann::json::parse(read_text(out / "summary.json"));
  ASSERT_TRUE(summary["failure"].is_string()) << summary.dump(2);
  EXPECT_NE(summary["failure"].get<std::string>().find("rejected"), std::string::npos);
  EXPECT_GT(summary["sim_time_s"].get<double>(), 5.0);
  EXPECT_LT(summary["sim_time_s"].get<double>(), 60.0);
  EXPECT_GT(summary["explored_ratio"].get<double>(), 0.0);
  // The server was still there: its figures and map came down.
  EXPECT_GT(summary["planner_stats"]["frames_integrated"].get<int>(), 10);
  EXPECT_GT(fs::file_size(out / "mesh.ply"), 1000u);
  EXPECT_TRUE(fs::exists(out / "map.bt"));
  EXPECT_EQ(summary["plots"], "ok");
  const auto sessions = run_command({kCli, "--server", server.address(), "session", "list"});
  EXPECT_EQ(sessions.out.find("s-"), std::string::npos) << "the session was deleted";
}

TEST(MissionRun, RealTimeFliesAtWallClockPaceWhileTheServerPlans) {
  const fs::path out = fresh_dir("real_time");
  const auto result = mission(
      {"run", kMission, "--out", out.string(), "--quiet", "--duration-s", "6", "--real-time"});
  ASSERT_EQ(result.exit_code, 0) << result.out << result.err;
  const auto summary = nlohmann::json::parse(read_text(out / "summary.json"));
  EXPECT_EQ(summary["mode"], "real-time");
  EXPECT_FALSE(summary["collided"].get<bool>());
  EXPECT_GE(summary["wall_time_s"].get<double>(), summary["sim_time_s"].get<double>())
      << "paced by the wall clock";
  EXPECT_GT(summary["planner_stats"]["counters"]["expansions"].get<int>(), 0);
}

TEST(MissionRun, AMistakeInTheMissionFileNamesTheKey) {
  const fs::path dir = fresh_dir("bad");
  fs::create_directories(dir);
  const MissionVariant misspelt("bad_key", "duration_s", "durration_s");
  const auto result = mission({"run", misspelt.path(), "--out", dir.string()});
  EXPECT_NE(result.exit_code, 0);
  EXPECT_NE(result.err.find("durration_s is not a mission key"), std::string::npos) << result.err;
}

TEST(WorldCheck, ListsAWorldsGeomsAndChecksAStart) {
  const std::string world = std::string(IPP_E2E_DIR) + "/worlds/two_rooms.xml";
  const auto free = run_command({kCli, "world", "check", world, "--start", "-3,0,1.5"});
  EXPECT_EQ(free.exit_code, 0) << free.err;
  EXPECT_NE(free.out.find("13 geoms (7 box, 1 capsule, 1 cylinder, 1 ellipsoid, 1 mesh, 1 plane, "
                          "1 sphere)"),
            std::string::npos)
      << free.out;
  EXPECT_NE(free.out.find("is free"), std::string::npos);
  const auto touching = run_command({kCli, "world", "check", world, "--start", "-5.5,0,1.5"});
  EXPECT_NE(touching.exit_code, 0);
  EXPECT_NE(touching.err.find("touches the world"), std::string::npos) << touching.err;
  // For scripts: the same, and the box the bounded geoms fill (the rooms'
  // walls reach 6.1 m out along x, 4.1 m along y, 3 m up).
  const auto json = run_command({kCli, "--json", "world", "check", world, "--start", "-5.5,0,1.5"});
  EXPECT_NE(json.exit_code, 0);
  const auto report = nlohmann::json::parse(json.out, nullptr, /*allow_exceptions=*/false);
  ASSERT_TRUE(report.is_object()) << json.out;
  EXPECT_EQ(report["geoms"], 13);
  EXPECT_EQ(report["types"]["mesh"], 1);
  EXPECT_NEAR(report["extent"]["max_m"][0].get<double>(), 6.1, 1e-6);
  EXPECT_NEAR(report["extent"]["min_m"][1].get<double>(), -4.1, 1e-6);
  EXPECT_NEAR(report["extent"]["max_m"][2].get<double>(), 3.0, 1e-6);
  EXPECT_EQ(report["start"]["free"], false);
  EXPECT_NEAR(report["start"]["contact_m"][0].get<double>(), -6.0, 0.05);
}

TEST(MissionSeries, TabulatesMeanAndSpreadPerPlanner) {
  const fs::path out = fresh_dir("series");
  const auto result =
      mission({"series", kMission, "--seeds", "2", "--planner", "exploration,rh-nbvp",
               "--duration-s", "8", "--jobs", "2", "--out", out.string(), "--reconnect-s", "5"});
  ASSERT_EQ(result.exit_code, 0) << result.out << result.err;
  // Said once, by the series: its runs, each with its own local server too,
  // are not given the option.
  EXPECT_NE(result.err.find("warning: --reconnect-s is for the link to --server"),
            std::string::npos)
      << result.err;
  EXPECT_EQ(read_text(out / "exploration" / "seed-1" / "mission.log").find("warning:"),
            std::string::npos);
  const std::string table = read_text(out / "series.md");
  EXPECT_NE(table.find("| exploration | 2 | 0 | 0 |"), std::string::npos) << table;
  EXPECT_NE(table.find("| rh-nbvp | 2 | 0 | 0 |"), std::string::npos) << table;
  EXPECT_NE(table.find(" ± "), std::string::npos);
  const auto rows = read_csv(out / "series.csv");
  ASSERT_EQ(rows.size(), 4u);
  for (const auto& row : rows) {
    EXPECT_EQ(row.at("exit_code"), "0");
    EXPECT_EQ(row.at("failed"), "0");
    EXPECT_GT(std::stod(row.at("explored_ratio")), 0.0);
  }
  EXPECT_TRUE(fs::exists(out / "rh-nbvp" / "seed-2" / "summary.json"));
}

// A later series adds seeds to an earlier one's, not the same seeds again.
TEST(MissionSeries, StartsAtTheFirstSeedItIsGiven) {
  const fs::path out = fresh_dir("series_first_seed");
  const auto result =
      mission({"series", kMission, "--first-seed", "11", "--seeds", "2", "--duration-s", "3",
               "--jobs", "2", "--out", out.string(), "--json"});
  ASSERT_EQ(result.exit_code, 0) << result.out << result.err;
  // --json: where the tables are, for scripts, rather than the table.
  const auto reported = nlohmann::json::parse(result.out, nullptr, /*allow_exceptions=*/false);
  ASSERT_TRUE(reported.is_object()) << result.out;
  EXPECT_EQ(reported["out_dir"], out.string());
  EXPECT_EQ(reported["runs"], 2);
  EXPECT_TRUE(reported["failed_logs"].empty());
  const auto rows = read_csv(out / "series.csv");
  ASSERT_EQ(rows.size(), 2u);
  EXPECT_EQ(rows[0].at("seed"), "11");
  EXPECT_EQ(rows[1].at("seed"), "12");
  for (const int seed : {11, 12}) {
    const auto summary = nlohmann::json::parse(
        read_text(out / "exploration" / ("seed-" + std::to_string(seed)) / "summary.json"));
    EXPECT_EQ(summary["seed"], seed) << summary.dump(2);
  }
  EXPECT_FALSE(fs::exists(out / "exploration" / "seed-1"));
  EXPECT_NE(read_text(out / "series.md").find("2 seed(s) per planner (11..12)"), std::string::npos);
}

TEST(MissionSeries, ACollidedRunCountsAndIsNotCalledFailed) {
  const fs::path out = fresh_dir("series_collided");
  // A body wider than the clearance the planner keeps: it touches a wall
  // within seconds of flight.
  const MissionVariant wide("wide_body", "seed: 7", "seed: 7\nvehicle: {collision_radius_m: 1.35}");
  const auto result = mission({"series", wide.path(), "--seeds", "1", "--out", out.string()});
  EXPECT_EQ(result.exit_code, 0) << result.err;
  const auto summary =
      nlohmann::json::parse(read_text(out / "exploration" / "seed-1" / "summary.json"));
  ASSERT_TRUE(summary["collided"].get<bool>()) << summary.dump(2);
  EXPECT_GT(summary["collision"]["time_s"].get<double>(), 1.0);
  std::array<char, 96> told{};
  std::snprintf(told.data(), told.size(),
                "exploration seed 1 collided at t = %.1f s (counted; see mission.log)",
                summary["collision"]["time_s"].get<double>());
  EXPECT_NE(result.err.find(told.data()), std::string::npos) << told.data() << "\n" << result.err;
  EXPECT_EQ(result.err.find("FAILED"), std::string::npos) << result.err;
  EXPECT_NE(read_text(out / "series.md").find("| exploration | 1 | 1 | 0 |"), std::string::npos);
  const auto rows = read_csv(out / "series.csv");
  ASSERT_EQ(rows.size(), 1u);
  EXPECT_NE(rows[0].at("exit_code"), "0") << "a collision ends the run non-zero";
  EXPECT_EQ(rows[0].at("collided"), "1");
  EXPECT_EQ(rows[0].at("failed"), "0");
}

// Whether any process's command line names `text`.
bool a_process_names(const std::string& text) {
  for (const auto& entry : fs::directory_iterator("/proc")) {
    const std::string cmdline = read_text(entry.path() / "cmdline");
    if (cmdline.find(text) != std::string::npos) return true;
  }
  return false;
}

TEST(MissionSeries, ARunThatCannotStartStopsTheRunsUnderWayBeforeTheSeriesFails) {
  const fs::path out = fresh_dir("series_unstartable");
  // The third run's directory cannot be made: a file has its name. The
  // first two have started by then.
  fs::create_directories(out / "exploration");
  std::ofstream(out / "exploration" / "seed-3") << "in the way\n";
  const auto result = mission({"series", kMission, "--seeds", "3", "--jobs", "3", "--duration-s",
                               "600", "--out", out.string()});
  EXPECT_NE(result.exit_code, 0);
  EXPECT_NE(result.err.find("seed-3"), std::string::npos) << result.err;
  EXPECT_TRUE(fs::exists(out / "exploration" / "seed-2" / "mission.log"));
  // Stopped and waited for: none is left running after the series.
  EXPECT_FALSE(a_process_names(out.string()));
}

TEST(MissionSeries, ACtrlCStopsTheRunsStartedAndTabulatesThem) {
  const fs::path out = fresh_dir("series_interrupted");
  ChildProcess cli({kCli, "mission", "series", kMission, "--seeds", "3", "--jobs", "1",
                    "--duration-s", "600", "--out", out.string()});
  const fs::path first = out / "exploration" / "seed-1";
  wait_for_evaluations(first / "metrics.csv", 2);
  cli.signal_group(SIGINT);
  EXPECT_EQ(cli.wait_for_exit(120s), 1);
  // The run, out of the terminal's group, was stopped by the series, in
  // order; the others never started.
  const auto summary = nlohmann::json::parse(read_text(first / "summary.json"));
  EXPECT_EQ(summary["failure"], "interrupted by SIGTERM");
  EXPECT_FALSE(fs::exists(out / "exploration" / "seed-2"));
  const auto rows = read_csv(out / "series.csv");
  ASSERT_EQ(rows.size(), 1u);
  EXPECT_EQ(rows[0].at("failed"), "1");
  EXPECT_NE(read_text(out / "series.md").find("| exploration | 0 | 0 | 1 |"), std::string::npos);
}

}  // namespace
}  // namespace ipp::testing
