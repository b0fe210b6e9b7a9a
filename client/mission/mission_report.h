#pragma once

#include <filesystem>
#include <fstream>
#include <optional>
#include <string>
#include <vector>

#include "ipp/v1/planning.pb.h"
#include "mission_record.h"

namespace ipp::client {

// Writes metrics.csv, trajectory.csv, top_view.csv and summary.json into
// `out_dir`, then the PNG plots (exploration.png, error.png, path.png) with
// matplotlib; a plotting failure is reported in summary.json and returned,
// never fatal. Returns the plotting problem, empty when the plots exist.
std::string write_mission_report(const MissionRecord& record, const std::string& out_dir);

// Creates `out_dir`, makes sure files can be written there (before a long
// flight, not after it), and deletes the files a mission writes into it, so
// that none left there by an earlier run passes for the next one's when that
// one stops early. Throws CommandError naming the directory.
void prepare_mission_outputs(const std::string& out_dir);
// The files a mission writes that are in `out_dir`, in a fixed order.
std::vector<std::string> mission_outputs_in(const std::string& out_dir);

// `path` opened for writing; CommandError naming it when it cannot be.
std::ofstream open_output(const std::filesystem::path& path);

// metrics.csv, row by row: the runner appends each tick as it comes, so that
// an interrupted mission keeps what it measured.
std::string metrics_csv_header();
std::string metrics_csv_line(const MetricsRow& row);

// A reconstruction error as people read it: "74.0 mm", or "none" while the
// map covers no surface point.
std::string error_text(const std::optional<double>& error_m);

// tree.csv: the planning tree at every evaluation tick, a node per line
// (parent 0 for the root), appended by the runner like metrics.csv.
std::string tree_csv_header();
std::string tree_csv_lines(double sim_time_s, const ipp::v1::GetTreeResponse& tree);

// First evaluation time at which `ratio` (explored or surface) reached
// `level`; negative when never.
double time_to_reach(const MissionRecord& record, double level, bool surface);

}  // namespace ipp::client
