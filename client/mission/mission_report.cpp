#include "mission_report.h"

#include <fmt/format.h>

#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "connection.h"
#include "result_file.h"
#include "subprocess.h"
#include "surface_error_cloud.h"

namespace ipp::client {

// The plotting script, embedded at build time (client/mission/plot_mission.py).
const std::vector<std::pair<std::string_view, std::string_view>>& embedded_scripts();

namespace {

namespace fs = std::filesystem;

// With the logs of the local server and of failed plotting: an earlier
// run's would pass for this one's.
constexpr std::array<const char*, 13> kMissionOutputs = {
    "summary.json", "metrics.csv", "trajectory.csv",    "tree.csv",        "top_view.csv",
    "mesh.ply",     "map.bt",      "surface_error.ply", "exploration.png", "error.png",
    "path.png",     "server.log",  "plots.log"};

void write_metrics(const MissionRecord& record, const fs::path& path) {
  ResultFile out(path);
  out << metrics_csv_header();
  for (const auto& row : record.metrics) out << metrics_csv_line(row);
  out.commit();
}

void write_trajectory(const MissionRecord& record, const fs::path& path) {
  ResultFile out(path);
  out << "sim_time_s,x_m,y_m,z_m,yaw_rad,vx_mps,vy_mps,vz_mps,segment\n";
  for (const auto& row : record.trajectory) {
    out << fmt::format("{:.3f},{:.4f},{:.4f},{:.4f},{:.4f},{:.4f},{:.4f},{:.4f},{}\n",
                       row.sim_time_s, row.position.x(), row.position.y(), row.position.z(),
                       row.yaw_rad, row.velocity.x(), row.velocity.y(), row.velocity.z(),
                       row.segment);
  }
  out.commit();
}

void write_summary(const nlohmann::json& json, const fs::path& path) {
  ResultFile out(path);
  out << json.dump(2) << "\n";
  out.commit();
}

// Header line, then one line per row of heights (row 0 at min y), empty
// where nothing is below.
void write_top_view(const sim::HeightMap& map, const fs::path& path) {
  ResultFile out(path);
  out << fmt::format("min_x_m={},min_y_m={},cell_m={},columns={},rows={}\n", map.min_x, map.min_y,
                     map.cell_m, map.columns, map.rows);
  for (int row = 0; row < map.rows; ++row) {
    for (int column = 0; column < map.columns; ++column) {
      const double h = map.heights[static_cast<std::size_t>(row) * map.columns + column];
      if (column > 0) out << ',';
      if (std::isfinite(h)) out << fmt::format("{:.2f}", h);
    }
    out << '\n';
  }
  out.commit();
}

nlohmann::json to_json(const Eigen::Vector3d& v) {
  return {v.x(), v.y(), v.z()};
}

nlohmann::json to_json(const AxisBox& box) {
  return {{"min_m", to_json(box.min)}, {"max_m", to_json(box.max)}};
}

nlohmann::json or_null(double seconds) {
  return seconds >= 0.0 ? nlohmann::json(seconds) : nlohmann::json(nullptr);
}
nlohmann::json or_null(const std::optional<double>& value) {
  return value ? nlohmann::json(*value) : nlohmann::json(nullptr);
}
// NaN where there is none, which CSV readers (Python's float, pandas) take.
std::string or_nan(const std::optional<double>& value) {
  return value ? fmt::format("{:.6f}", *value) : "nan";
}

// Null when the server was gone before it gave them.
nlohmann::json planner_stats(const std::optional<ipp::v1::SessionStats>& final_stats) {
  if (!final_stats) return nullptr;
  nlohmann::json stats;
  for (const auto& [name, value] : final_stats->counters()) stats["counters"][name] = value;
  for (const auto& t : final_stats->timings()) {
    stats["timings_ms"][t.stage()] = {
        {"count", t.count()}, {"mean", t.mean_ms()}, {"max", t.max_ms()}};
  }
  stats["tree_size"] = final_stats->tree_size();
  stats["frames_integrated"] = final_stats->frames_integrated();
  stats["map_voxels"] = final_stats->map_voxels();
  stats["map_bytes"] = final_stats->map_bytes();
  return stats;
}

nlohmann::json summary(const MissionRecord& record) {
  const auto& spec = record.spec;
  const MetricsRow last = record.metrics.empty() ? MetricsRow{} : record.metrics.back();
  return {
      {"mission", spec.source_path},
      {"scene", spec.scene_path},
      {"planner", spec.planner},
      {"seed", spec.seed},
      {"mode", spec.real_time ? "real-time" : "lock-step"},
      {"server", record.server},
      {"session_id", record.session_id},
      {"bounds", to_json(spec.bounds)},
      {"target", to_json(spec.target)},
      {"duration_s", spec.duration_s},
      {"sim_time_s", record.sim_time_s},
      {"wall_time_s", record.wall_time_s},
      {"wall_over_sim", record.sim_time_s > 0.0 ? record.wall_time_s / record.sim_time_s : 0.0},
      {"evaluation_wall_s", record.evaluation_wall_s},
      {"explored_ratio", last.quality.explored_ratio},
      {"surface_coverage", last.quality.surface_coverage},
      {"mean_error_m", or_null(last.quality.mean_error_m)},
      {"rmse_m", or_null(last.quality.rmse_m)},
      {"distance_m", record.distance_m},
      {"time_to_explored_95_s", or_null(time_to_reach(record, 0.95, false))},
      {"time_to_surface_95_s", or_null(time_to_reach(record, 0.95, true))},
      {"collided", record.collided},
      {"collision", record.collided
                        ? nlohmann::json{{"time_s", record.collision_time_s},
                                         {"position_m", to_json(record.collision_point)}}
                        : nlohmann::json(nullptr)},
      {"finished", record.finished},
      {"failure",
       record.failure.empty() ? nlohmann::json(nullptr) : nlohmann::json(record.failure)},
      {"segments", record.segments_by_reason},
      {"frames_sent", record.frames_sent},
      {"link_recoveries", record.link_recoveries},
      {"max_speed_mps", record.max_speed_mps},
      {"max_tracking_error_m", record.max_tracking_error_m},
      {"ground_truth",
       {{"surface_points", last.quality.surface_points},
        {"volume_points", last.quality.volume_points}}},
      {"planner_stats", planner_stats(record.final_stats)},
  };
}

std::string_view plot_script() {
  for (const auto& [name, text] : embedded_scripts()) {
    if (name == "plot_mission") return text;
  }
  return {};
}

// Runs the embedded matplotlib script with Debian's python3 (where
// python3-matplotlib lives); returns what went wrong, empty on success.
std::string make_plots(const fs::path& out_dir) {
  const fs::path script = out_dir / ".plot_mission.py";
  open_output(script) << plot_script();
  const fs::path log = out_dir / "plots.log";
  const std::string python = fs::exists("/usr/bin/python3") ? "/usr/bin/python3" : "python3";
  // In a process group of its own, which a Ctrl-C at the terminal does not
  // reach: the mission's InterruptionGuard takes it, and the plots are made
  // whole (std::system would have had the signal kill python alone).
  const pid_t plotter = spawn_logged({python, script.string(), out_dir.string()}, log.string());
  // Bounded, so that a python that hangs (a wedged font cache, say) cannot
  // hold a mission, or a series waiting for it, for ever: the longest
  // missions' plots take seconds.
  constexpr auto kPlotLimit = std::chrono::minutes(10);
  const std::optional<int> status = wait_for_exit(plotter, kPlotLimit);
  if (!status) stop_processes({plotter}, std::chrono::seconds(5));
  fs::remove(script);
  if (status == 0) {
    fs::remove(log);
    return "";
  }
  if (!status) return "plotting took over 10 min and was stopped; see " + log.string();
  return "plotting failed; see " + log.string();
}

}  // namespace

std::ofstream open_output(const std::filesystem::path& path) {
  std::ofstream out(path);
  if (!out) throw CommandError("cannot write " + path.string());
  return out;
}

void prepare_mission_outputs(const std::string& out_dir) {
  const fs::path out(out_dir);
  std::error_code error;
  fs::create_directories(out, error);
  if (error) throw CommandError("cannot create " + out_dir + ": " + error.message());
  const fs::path probe = out / ".ipp-write-check";
  if (!std::ofstream(probe)) throw CommandError("cannot write files in " + out_dir);
  fs::remove(probe);
  for (const char* name : kMissionOutputs) {
    fs::remove(out / name, error);
    if (error)
      throw CommandError("cannot remove " + (out / name).string() + ": " + error.message());
  }
}

std::vector<std::string> mission_outputs_in(const std::string& out_dir) {
  std::vector<std::string> present;
  for (const char* name : kMissionOutputs) {
    if (fs::exists(fs::path(out_dir) / name)) present.emplace_back(name);
  }
  return present;
}

std::string metrics_csv_header() {
  return "sim_time_s,wall_time_s,explored_ratio,surface_coverage,mean_error_m,rmse_m,distance_m,"
         "tree_size\n";
}

std::string metrics_csv_line(const MetricsRow& row) {
  return fmt::format("{:.3f},{:.3f},{:.6f},{:.6f},{},{},{:.3f},{}\n", row.sim_time_s,
                     row.wall_time_s, row.quality.explored_ratio, row.quality.surface_coverage,
                     or_nan(row.quality.mean_error_m), or_nan(row.quality.rmse_m), row.distance_m,
                     row.tree_size);
}

std::string error_text(const std::optional<double>& error_m) {
  return error_m ? fmt::format("{:.1f} mm", 1000.0 * *error_m) : "none";
}

std::string tree_csv_header() {
  return "sim_time_s,node_id,parent_id,x_m,y_m,z_m,yaw_rad,gain,cost,value\n";
}

std::string tree_csv_lines(double sim_time_s, const ipp::v1::GetTreeResponse& tree) {
  std::string lines;
  for (const auto& node : tree.nodes()) {
    lines +=
        fmt::format("{:.3f},{},{},{:.4f},{:.4f},{:.4f},{:.4f},{:.6g},{:.6g},{:.6g}\n", sim_time_s,
                    node.node_id(), node.parent_id(), node.position_m().x(), node.position_m().y(),
                    node.position_m().z(), node.yaw_rad(), node.gain(), node.cost(), node.value());
  }
  return lines;
}

double time_to_reach(const MissionRecord& record, double level, bool surface) {
  for (const auto& row : record.metrics) {
    const double ratio = surface ? row.quality.surface_coverage : row.quality.explored_ratio;
    if (ratio >= level) return row.sim_time_s;
  }
  return -1.0;
}

std::string write_mission_report(const MissionRecord& record, const std::string& out_dir) {
  const fs::path out(out_dir);
  write_metrics(record, out / "metrics.csv");
  write_trajectory(record, out / "trajectory.csv");
  write_top_view(record.top_view, out / "top_view.csv");
  if (!record.final_surface_samples.empty()) {
    write_surface_error_cloud(record.surface_points, record.final_surface_samples,
                              record.truncation_m, out / "surface_error.ply");
  }
  auto json = summary(record);
  write_summary(json, out / "summary.json");
  const std::string plot_problem = record.metrics.empty()
                                       ? "no plots: the mission ended before its first evaluation"
                                       : make_plots(out);
  json["plots"] = plot_problem.empty() ? "ok" : plot_problem;
  write_summary(json, out / "summary.json");
  return plot_problem;
}

}  // namespace ipp::client
