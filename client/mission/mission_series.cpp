#include "mission_series.h"

#include <fmt/format.h>
#include <signal.h>
#include <sys/types.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <deque>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <nlohmann/json.hpp>
#include <thread>

#include "connection.h"
#include "interruption.h"
#include "mission_spec.h"
#include "result_file.h"
#include "subprocess.h"

namespace ipp::client {
namespace {

namespace fs = std::filesystem;

struct Run {
  std::string planner;
  int seed = 0;
  fs::path out_dir;
  // False for runs an interruption kept from starting.
  bool started = false;
  int exit_code = -1;
  nlohmann::json summary;

  // Ran to its end (or into a collision): its figures count. A run that
  // failed midway leaves a summary of what it measured until then, which
  // would pull the means down.
  bool measured() const {
    return summary.is_object() && summary.value("failure", nlohmann::json()).is_null();
  }
  bool collided() const { return measured() && summary.value("collided", false); }
  // For the progress lines, by what the tables make of the run: a collision
  // ends it non-zero, yet it counts.
  std::string outcome() const {
    if (!measured()) return "FAILED (see mission.log)";
    if (collided()) {
      const auto collision = summary.find("collision");
      return collision != summary.end() && collision->is_object()
                 ? fmt::format("collided at t = {:.1f} s (counted; see mission.log)",
                               collision->value("time_s", 0.0))
                 : "collided (counted; see mission.log)";
    }
    return exit_code == 0
               ? "done"
               : fmt::format("done, exit status {} (counted; see mission.log)", exit_code);
  }
};

// The figures tabulated, as summary.json keys, with how to show them.
struct Column {
  const char* key;
  const char* heading;
  double scale;
  const char* format;
};

constexpr Column kColumns[] = {
    {"explored_ratio", "explored [%]", 100.0, "{:.1f}"},
    {"surface_coverage", "surface [%]", 100.0, "{:.1f}"},
    {"mean_error_m", "mean error [cm]", 100.0, "{:.2f}"},
    {"rmse_m", "RMSE [cm]", 100.0, "{:.2f}"},
    {"distance_m", "flown [m]", 1.0, "{:.0f}"},
    {"time_to_explored_95_s", "t explored 95% [s]", 1.0, "{:.0f}"},
    {"time_to_surface_95_s", "t surface 95% [s]", 1.0, "{:.0f}"},
    {"wall_over_sim", "wall/sim", 1.0, "{:.3f}"},
};

std::vector<std::string> run_arguments(const SeriesOptions& options, const Run& run) {
  // This very program, even once a rebuild has replaced its file.
  std::vector<std::string> argv = {"/proc/self/exe",
                                   "mission",
                                   "run",
                                   options.mission_path,
                                   "--out",
                                   run.out_dir.string(),
                                   "--seed",
                                   std::to_string(run.seed),
                                   "--planner",
                                   run.planner,
                                   "--quiet"};
  if (options.duration_s > 0.0) {
    argv.insert(argv.end(), {"--duration-s", fmt::format("{}", options.duration_s)});
  }
  argv.insert(argv.end(), {"--timeout-s", fmt::format("{}", options.client.timeout_s)});
  // Without a server each run starts its own, which takes none of the link's
  // options.
  if (options.client.server.empty()) return argv;
  argv.insert(argv.end(), {"--server", options.client.server, "--reconnect-s",
                           fmt::format("{}", options.client.reconnect_s)});
  // A token from IPP_TOKEN reaches the runs through their environment.
  const ClientCredentials& credentials = options.client.credentials;
  if (!credentials.tls_ca_file.empty()) {
    argv.insert(argv.end(), {"--tls-ca", credentials.tls_ca_file});
  } else if (credentials.tls) {
    argv.push_back("--tls");
  }
  if (!credentials.tls_server_name.empty()) {
    argv.insert(argv.end(), {"--tls-server-name", credentials.tls_server_name});
  }
  if (!credentials.tls_cert_file.empty()) {
    argv.insert(argv.end(),
                {"--tls-cert", credentials.tls_cert_file, "--tls-key", credentials.tls_key_file});
  }
  if (!credentials.token_file.empty()) {
    argv.insert(argv.end(), {"--token-file", credentials.token_file});
  }
  return argv;
}

// What a run stopped by the series may take to write what it has.
constexpr std::chrono::seconds kRunStopGrace{60};

void execute(const SeriesOptions& options, std::vector<Run>& runs) {
  std::deque<std::size_t> waiting;
  for (std::size_t i = 0; i < runs.size(); ++i) waiting.push_back(i);
  std::map<pid_t, std::size_t> running;
  bool stopping = false;
  try {
    while (!waiting.empty() || !running.empty()) {
      if (!stopping && InterruptionGuard::received() != nullptr) {
        stopping = true;
        waiting.clear();
        // Each run stops at its next step and writes what it has.
        for (const auto& entry : running) kill(entry.first, SIGTERM);
      }
      while (!waiting.empty() && static_cast<int>(running.size()) < options.jobs) {
        auto& run = runs[waiting.front()];
        waiting.pop_front();
        run.started = true;
        fs::create_directories(run.out_dir);
        fs::remove(run.out_dir / "summary.json");  // never read a previous run's figures
        fs::remove(run.out_dir / "mission.log");   // nor show its log for this one's
        std::cerr << fmt::format("series: {} seed {} -> {}\n", run.planner, run.seed,
                                 run.out_dir.string());
        running[spawn_logged(run_arguments(options, run), (run.out_dir / "mission.log").string())] =
            static_cast<std::size_t>(&run - runs.data());
      }
      for (auto it = running.begin(); it != running.end();) {
        if (const auto code = wait_for_exit(it->first, std::chrono::milliseconds(0))) {
          auto& run = runs[it->second];
          run.exit_code = *code;
          std::ifstream in(run.out_dir / "summary.json");
          if (in) run.summary = nlohmann::json::parse(in, nullptr, false);
          std::cerr << fmt::format("series: {} seed {} {}\n", run.planner, run.seed, run.outcome());
          it = running.erase(it);
        } else {
          ++it;
        }
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(200));
    }
  } catch (...) {
    // A run that could not start, say: those under way are stopped as an
    // interruption stops them, and waited for rather than left running
    // past the series.
    std::vector<pid_t> pids;
    for (const auto& entry : running) pids.push_back(entry.first);
    stop_processes(pids, kRunStopGrace);
    throw;
  }
}

std::string cell(const std::vector<double>& values, const Column& column, std::size_t runs) {
  if (values.empty()) return "never";
  double mean = 0.0;
  for (double v : values) mean += v;
  mean /= values.size();
  double variance = 0.0;
  for (double v : values) variance += (v - mean) * (v - mean);
  const double std_dev = values.size() > 1 ? std::sqrt(variance / (values.size() - 1)) : 0.0;
  std::string text =
      fmt::format("{} ± {}", fmt::format(fmt::runtime(column.format), mean * column.scale),
                  fmt::format(fmt::runtime(column.format), std_dev * column.scale));
  // Times reached by only some runs say so.
  if (values.size() < runs) text += fmt::format(" ({}/{})", values.size(), runs);
  return text;
}

std::string markdown_table(const SeriesOptions& options, const std::vector<Run>& runs,
                           const std::vector<std::string>& planners) {
  std::string out = fmt::format(
      "# {} — {} seed(s) per planner ({}..{})\n\n| planner | runs | collisions | failed |",
      fs::path(options.mission_path).filename().string(), options.seeds, options.first_seed,
      options.first_seed + options.seeds - 1);
  std::string rule = "|---|---|---|---|";
  for (const auto& column : kColumns) {
    out += fmt::format(" {} |", column.heading);
    rule += "---|";
  }
  out += "\n" + rule + "\n";
  for (const auto& planner : planners) {
    std::size_t ok = 0;
    int collisions = 0;
    int failed = 0;
    std::map<std::string, std::vector<double>> values;
    for (const auto& run : runs) {
      if (run.planner != planner || !run.started) continue;
      // A collided run ends non-zero but still has its figures: it counts.
      if (!run.measured()) {
        ++failed;
        continue;
      }
      ++ok;
      collisions += run.collided() ? 1 : 0;
      for (const auto& column : kColumns) {
        const auto& v = run.summary[column.key];
        if (v.is_number()) values[column.key].push_back(v.get<double>());
      }
    }
    out += fmt::format("| {} | {} | {} | {} |", planner, ok, collisions, failed);
    for (const auto& column : kColumns) {
      out += fmt::format(" {} |", cell(values[column.key], column, ok));
    }
    out += "\n";
  }
  return out;
}

void write_csv(const std::vector<Run>& runs, const fs::path& path) {
  ResultFile file(path);
  std::ofstream& out = file.stream();
  out << "planner,seed,exit_code,collided,failed";
  for (const auto& column : kColumns) out << ',' << column.key;
  out << '\n';
  for (const auto& run : runs) {
    if (!run.started) continue;
    const bool has = run.measured();
    out << run.planner << ',' << run.seed << ',' << run.exit_code << ',' << (run.collided() ? 1 : 0)
        << ',' << (has ? 0 : 1);
    for (const auto& column : kColumns) {
      out << ',';
      if (has && run.summary[column.key].is_number()) out << run.summary[column.key].get<double>();
    }
    out << '\n';
  }
  file.commit();
}

}  // namespace

SeriesResult run_series(const SeriesOptions& options) {
  std::vector<std::string> planners = options.planners;
  if (planners.empty()) planners.push_back(load_mission(options.mission_path).planner);
  // Each planner's runs write into a directory of its name.
  for (std::size_t i = 0; i < planners.size(); ++i) {
    if (std::find(planners.begin(), planners.begin() + i, planners[i]) != planners.begin() + i) {
      throw CommandError("--planner names '" + planners[i] + "' twice");
    }
  }
  std::vector<Run> runs;
  for (const auto& planner : planners) {
    for (int seed = options.first_seed; seed < options.first_seed + options.seeds; ++seed) {
      Run run;
      run.planner = planner;
      run.seed = seed;
      run.out_dir = fs::path(options.out_dir) / planner / fmt::format("seed-{}", seed);
      runs.push_back(std::move(run));
    }
  }
  const InterruptionGuard interruption;
  // For the tables, should a signal come before the first run.
  fs::create_directories(options.out_dir);
  execute(options, runs);
  write_csv(runs, fs::path(options.out_dir) / "series.csv");
  const std::string table = markdown_table(options, runs, planners);
  ResultFile markdown(fs::path(options.out_dir) / "series.md");
  markdown << table;
  markdown.commit();
  if (const char* signal_name = InterruptionGuard::received()) {
    throw CommandError(
        fmt::format("the series was interrupted by {}; the runs it started are in {}", signal_name,
                    options.out_dir));
  }
  SeriesResult result{table, runs.size(), {}};
  for (const auto& run : runs) {
    if (!run.measured()) result.failed_logs.push_back((run.out_dir / "mission.log").string());
  }
  return result;
}

}  // namespace ipp::client
