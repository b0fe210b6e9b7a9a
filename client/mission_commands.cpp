#include "mission_commands.h"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <filesystem>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>

#include "interruption.h"
#include "mission/mission_report.h"
#include "mission/mission_runner.h"
#include "mission/mission_series.h"
#include "mission/mission_spec.h"
#include "number_range.h"

namespace ipp::client {
namespace {

struct RunArguments {
  std::string mission_path;
  std::string out_dir;
  std::optional<uint64_t> seed;
  std::optional<double> duration_s;
  std::string planner;
  bool real_time = false;
  bool quiet = false;
};

std::string default_out_dir(const MissionSpec& spec) {
  return (std::filesystem::path("results") /
          fmt::format("{}-{}-seed{}", std::filesystem::path(spec.source_path).stem().string(),
                      spec.planner, spec.seed))
      .string();
}

std::string outcome(const MissionRecord& record) {
  if (!record.failure.empty()) {
    return fmt::format("FAILED at t = {:.1f} s: {}", record.sim_time_s, record.failure);
  }
  if (record.collided) {
    return fmt::format("COLLIDED at t = {:.1f} s near ({:.2f}, {:.2f}, {:.2f})",
                       record.collision_time_s, record.collision_point.x(),
                       record.collision_point.y(), record.collision_point.z());
  }
  return record.finished ? "finished, nothing left to gain" : "completed";
}

void print_result(const ClientOptions& options, const MissionRecord& record,
                  const std::string& out_dir, const std::string& plot_problem) {
  if (options.json) {
    std::cout << nlohmann::json{{"out_dir", out_dir},
                                {"collided", record.collided},
                                {"failed", !record.failure.empty()}}
                     .dump()
              << "\n";
    return;
  }
  const MetricsRow last = record.metrics.empty() ? MetricsRow{} : record.metrics.back();
  std::cout << fmt::format(
      "mission {} with {} (seed {}): {}\n"
      "  simulated {:.0f} s in {:.0f} s of wall time (wall/sim {:.3f})\n"
      "  explored {:.1f} %, surface coverage {:.1f} %, mean error {}, RMSE {}\n"
      "  flown {:.0f} m, tree {} nodes\n"
      "  results in {}/ ({})\n",
      std::filesystem::path(record.spec.source_path).filename().string(), record.spec.planner,
      record.spec.seed, outcome(record), record.sim_time_s, record.wall_time_s,
      record.sim_time_s > 0 ? record.wall_time_s / record.sim_time_s : 0.0,
      100 * last.quality.explored_ratio, 100 * last.quality.surface_coverage,
      error_text(last.quality.mean_error_m), error_text(last.quality.rmse_m), record.distance_m,
      last.tree_size, out_dir, fmt::join(mission_outputs_in(out_dir), ", "));
  if (record.link_recoveries > 0) {
    std::cout << fmt::format("  the link to the server dropped and came back {} time{}\n",
                             record.link_recoveries, record.link_recoveries == 1 ? "" : "s");
  }
  if (!plot_problem.empty()) std::cout << "  warning: " << plot_problem << "\n";
}

using LinkOptions = std::vector<const CLI::Option*>;

// A mission without --server starts its own local server: plaintext, without
// tokens, and not ridden out when lost. (IPP_TOKEN, set for the shell rather
// than for this command, goes unused unremarked.)
void warn_of_unused_link_options(const ClientOptions& options, const LinkOptions& link_options) {
  if (!options.server.empty()) return;
  std::vector<std::string> given;
  for (const CLI::Option* option : link_options) {
    if (option->count() > 0) given.push_back(option->get_name());
  }
  if (given.empty()) return;
  std::cerr << fmt::format(
      "warning: {} {} for the link to --server; this mission starts its own local server, "
      "plaintext and without tokens, and leaves {} out\n",
      fmt::join(given, ", "), given.size() == 1 ? "is" : "are", given.size() == 1 ? "it" : "them");
}

void add_run(CLI::App& parent, const ClientOptions& options, const LinkOptions& link_options) {
  auto* command = parent.add_subcommand(
      "run",
      "Fly a mission in the simulator against the planner and report how it went (Ctrl-C, or "
      "a failure midway, stops it and keeps what it flew and measured)");
  auto args = std::make_shared<RunArguments>();
  command->add_option("mission", args->mission_path, "Mission file (YAML)")
      ->required()
      ->check(CLI::ExistingFile);
  command->add_option("--out", args->out_dir,
                      "Output directory (default results/<mission>-<planner>-seed<N>)");
  // As a mission file's seed.
  command->add_option("--seed", args->seed, "Seed of every random choice (overrides the file)")
      ->check(whole_number_in(0, 9'000'000'000'000'000));
  command->add_option("--duration-s", args->duration_s, "Simulated duration (overrides the file)")
      ->check(number_in(1.0, 86400.0));
  command->add_option("--planner", args->planner, "Planner preset (overrides the file)");
  command->add_flag("--real-time", args->real_time,
                    "Fly in real time with the server planning continuously (default lock-step)");
  command->add_flag("--quiet", args->quiet, "No progress line");
  command->callback([&options, link_options, args] {
    warn_of_unused_link_options(options, link_options);
    MissionSpec spec;
    try {
      spec = load_mission(args->mission_path);
    } catch (const std::runtime_error& e) {
      throw CommandError(e.what());
    }
    if (args->seed) spec.seed = *args->seed;
    if (args->duration_s) spec.duration_s = *args->duration_s;
    if (!args->planner.empty()) spec.planner = args->planner;
    if (args->real_time) spec.real_time = true;
    try {
      check_mission_scales(spec);
    } catch (const std::runtime_error& e) {
      throw CommandError(std::string(e.what()) + (args->duration_s ? " (with --duration-s)" : ""));
    }
    MissionOptions mission;
    mission.out_dir = args->out_dir.empty() ? default_out_dir(spec) : args->out_dir;
    mission.server = options.server;
    mission.client = options;
    mission.progress = !args->quiet;
    // Through the report too: a signal while it is written must not cut it.
    const InterruptionGuard interruption;
    const auto record = run_mission(spec, mission);
    const std::string plot_problem = write_mission_report(record, mission.out_dir);
    print_result(options, record, mission.out_dir, plot_problem);
    if (!record.failure.empty()) {
      throw CommandError("the mission failed: " + record.failure +
                         "; what it flew and measured until then is in " + mission.out_dir);
    }
    if (record.collided) throw CommandError("the vehicle collided; see " + mission.out_dir);
  });
}

void add_series(CLI::App& parent, const ClientOptions& options, const LinkOptions& link_options) {
  auto* command = parent.add_subcommand(
      "series",
      "Run a mission for several seeds and planners; tabulate mean and spread (Ctrl-C stops the "
      "runs under way and tabulates the runs started); ends with status 1 when a run failed");
  auto args = std::make_shared<SeriesOptions>();
  command->add_option("mission", args->mission_path, "Mission file (YAML)")
      ->required()
      ->check(CLI::ExistingFile);
  command->add_option("--seeds", args->seeds, "Number of seeds per planner")
      ->capture_default_str()
      ->check(CLI::Range(1, 1000));
  command
      ->add_option("--first-seed", args->first_seed,
                   "First seed: a series runs --first-seed .. --first-seed + --seeds - 1, so "
                   "that a later series runs other seeds than an earlier one (its tables hold "
                   "its own runs)")
      ->capture_default_str()
      ->check(CLI::Range(1, 1000000));
  command->add_option("--planner", args->planners, "Planner presets, comma separated")
      ->delimiter(',');
  command->add_option("--out", args->out_dir, "Output directory")->capture_default_str();
  command->add_option("--jobs", args->jobs, "Missions run at once")
      ->capture_default_str()
      ->check(CLI::Range(1, 64));
  command->add_option("--duration-s", args->duration_s, "Simulated duration of each run")
      ->check(number_in(1.0, 86400.0));
  command->callback([&options, link_options, args] {
    warn_of_unused_link_options(options, link_options);
    args->client = options;
    const SeriesResult series = run_series(*args);
    if (options.json) {
      std::cout << nlohmann::json{{"out_dir", args->out_dir},
                                  {"tables", {"series.md", "series.csv"}},
                                  {"runs", series.runs},
                                  {"failed_logs", series.failed_logs}}
                       .dump()
                << "\n";
    } else {
      std::cout << series.table;
      std::cout << "runs and tables in " << args->out_dir << "/ (series.md, series.csv)\n";
    }
    // A script must not take a series of failed runs for a measured one.
    if (!series.failed_logs.empty()) {
      throw CommandError(
          fmt::format("{} of {} runs failed (see {}); the tables in {} leave them out",
                      series.failed_logs.size(), series.runs, fmt::join(series.failed_logs, ", "),
                      args->out_dir));
    }
  });
}

}  // namespace

void add_mission_commands(CLI::App& app, const ClientOptions& options,
                          const LinkOptions& link_options) {
  auto* mission = app.add_subcommand("mission", "Simulated missions: fly, sense, measure");
  mission->require_subcommand(1);
  add_run(*mission, options, link_options);
  add_series(*mission, options, link_options);
}

}  // namespace ipp::client
