#include "map_commands.h"

#include <fmt/format.h>

#include <iostream>
#include <nlohmann/json.hpp>
#include <string>
#include <string_view>

#include "interruption.h"
#include "output.h"
#include "planner_calls.h"

namespace ipp::client {
namespace {

void report_file(const ClientOptions& options, const std::string& path, std::size_t bytes) {
  std::cout << (options.json ? nlohmann::json{{"path", path}, {"bytes", bytes}}.dump() + "\n"
                             : fmt::format("wrote {} ({} bytes)\n", path, bytes));
}

// "FREE" for VOXEL_STATE_FREE; a state this client does not know (from a
// newer server) by its number.
std::string state_name(ipp::v1::VoxelState state) {
  constexpr std::string_view kPrefix = "VOXEL_STATE_";
  const std::string& name = ipp::v1::VoxelState_Name(state);
  if (name.starts_with(kPrefix)) return name.substr(kPrefix.size());
  return "state " + std::to_string(static_cast<int>(state));
}

void add_stats(CLI::App& parent, const ClientOptions& options) {
  auto* command = parent.add_subcommand("stats", "Frames, map size and stage timings");
  auto id = std::make_shared<std::string>();
  command->add_option("session_id", *id, "Session id")->required();
  command->callback([&options, id] {
    const auto stats = PlannerCalls(options).stats(*id);
    if (options.json) {
      std::cout << to_json(stats) << "\n";
      return;
    }
    std::cout << fmt::format(
        "frames   {} received, {} integrated, {} duplicate, {} rejected\n"
        "map      {} blocks, {} voxels, {:.1f} MiB\n"
        "tree     {} nodes\n",
        stats.frames_received(), stats.frames_integrated(), stats.frames_duplicate(),
        stats.frames_rejected(), stats.map_blocks(), stats.map_voxels(),
        stats.map_bytes() / 1048576.0, stats.tree_size());
    for (const auto& t : stats.timings()) {
      std::cout << fmt::format("{:<24} {:>8} runs  mean {:8.2f} ms  max {:8.2f} ms\n", t.stage(),
                               t.count(), t.mean_ms(), t.max_ms());
    }
  });
}

void add_query(CLI::App& parent, const ClientOptions& options) {
  auto* command = parent.add_subcommand("query", "State, distance and weight at points");
  auto id = std::make_shared<std::string>();
  auto points = std::make_shared<std::vector<std::vector<double>>>();
  command->add_option("session_id", *id, "Session id")->required();
  command->add_option("--point", *points, "x,y,z in metres (repeatable)")
      ->required()
      ->expected(3)
      ->delimiter(',')
      ->allow_extra_args(false);
  command->callback([&options, id, points] {
    ipp::v1::QueryMapRequest request;
    request.set_session_id(*id);
    for (const auto& p : *points) {
      // CLI11 does not hold a repeated option's groups to expected(3).
      if (p.size() != 3) {
        throw CommandError(
            fmt::format("--point: takes x,y,z, three numbers (got {} in one point)", p.size()));
      }
      auto* point = request.add_points_m();
      point->set_x(p[0]);
      point->set_y(p[1]);
      point->set_z(p[2]);
    }
    const auto response = PlannerCalls(options).query(request);
    if (options.json) {
      std::cout << to_json(response) << "\n";
      return;
    }
    for (int i = 0; i < response.samples_size(); ++i) {
      const auto& s = response.samples(i);
      const auto& p = request.points_m(i);
      std::cout << fmt::format("[{:g}, {:g}, {:g}]  {:<8} distance {:+.3f} m{}  weight {:.4f}\n",
                               p.x(), p.y(), p.z(), state_name(s.state()), s.distance_m(),
                               s.interpolated() ? "" : " (voxel)", s.weight());
    }
  });
}

void add_mesh(CLI::App& parent, const ClientOptions& options) {
  auto* command = parent.add_subcommand(
      "mesh", "Download the TSDF mesh as binary PLY (Ctrl-C cancels it and leaves no file)");
  auto id = std::make_shared<std::string>();
  auto path = std::make_shared<std::string>("mesh.ply");
  command->add_option("session_id", *id, "Session id")->required();
  command->add_option("--out", *path, "Output file")->capture_default_str();
  command->callback([&options, id, path] {
    const InterruptionGuard interruption;
    report_file(options, *path, PlannerCalls(options).download_mesh(*id, *path, OnSignal::kCancel));
  });
}

void add_octomap(CLI::App& parent, const ClientOptions& options) {
  auto* command = parent.add_subcommand(
      "octomap", "Download the OctoMap, .bt or .ot (Ctrl-C cancels it and leaves no file)");
  auto id = std::make_shared<std::string>();
  auto path = std::make_shared<std::string>("map.bt");
  auto format = std::make_shared<std::string>("bt");
  command->add_option("session_id", *id, "Session id")->required();
  command->add_option("--out", *path, "Output file")->capture_default_str();
  command->add_option("--format", *format, "bt (binary) or ot (full)")
      ->check(CLI::IsMember({"bt", "ot"}))
      ->capture_default_str();
  command->callback([&options, id, path, format] {
    const InterruptionGuard interruption;
    const auto bytes = PlannerCalls(options).download_occupancy_map(
        *id,
        *format == "ot" ? ipp::v1::OCCUPANCY_FORMAT_OCTOMAP_OT
                        : ipp::v1::OCCUPANCY_FORMAT_OCTOMAP_BT,
        *path, OnSignal::kCancel);
    report_file(options, *path, bytes);
  });
}

}  // namespace

void add_map_commands(CLI::App& app, const ClientOptions& options) {
  auto* map = app.add_subcommand("map", "Read a session's map: stats, queries, mesh, OctoMap");
  map->require_subcommand(1);
  add_stats(*map, options);
  add_query(*map, options);
  add_mesh(*map, options);
  add_octomap(*map, options);
}

}  // namespace ipp::client
