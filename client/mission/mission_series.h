#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "connection.h"

namespace ipp::client {

struct SeriesOptions {
  std::string mission_path;
  std::string out_dir = "results/series";
  std::vector<std::string> planners;  // empty: the mission's own
  int first_seed = 1;
  int seeds = 3;            // seeds first_seed .. first_seed + seeds - 1
  int jobs = 1;             // missions run at once
  double duration_s = 0.0;  // 0: the mission's own
  // Passed on to every run; an empty server: each run starts its own.
  ClientOptions client;
};

struct SeriesResult {
  std::string table;  // series.md
  std::size_t runs = 0;
  // Of the runs that failed (a collided run has not: its figures count).
  std::vector<std::string> failed_logs;
};

// Runs every planner x seed as a separate `ipp mission run` (each into
// OUT/<planner>/seed-<n>/), then writes series.csv (one row per run) and
// series.md (mean +- std per planner) into OUT.
// SIGINT or SIGTERM stop every run at its next step and start no more; the
// tables of the runs started are written, then CommandError says so.
SeriesResult run_series(const SeriesOptions& options);

}  // namespace ipp::client
