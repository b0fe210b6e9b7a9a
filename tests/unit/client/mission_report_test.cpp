#include "mission/mission_report.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <nlohmann/json.hpp>
#include <string>

#include "connection.h"

namespace ipp::client {
namespace {

// A map that covers no surface point has no reconstruction error, which the
// figures must not show as an error of zero (a run that collided before
// its first frame would pull a series' mean error down).
TEST(MissionReport, AMapCoveringNoSurfaceShowsNoErrorRatherThanZero) {
  MetricsRow row;
  row.quality.explored_ratio = 0.25;
  EXPECT_NE(metrics_csv_line(row).find(",0.000000,nan,nan,"), std::string::npos)
      << metrics_csv_line(row);
  EXPECT_EQ(error_text(row.quality.mean_error_m), "none");
  row.quality.mean_error_m = 0.0123;
  row.quality.rmse_m = 0.02;
  EXPECT_NE(metrics_csv_line(row).find(",0.012300,0.020000,"), std::string::npos)
      << metrics_csv_line(row);
  EXPECT_EQ(error_text(row.quality.mean_error_m), "12.3 mm");
}

TEST(MissionReport, PreparingTheOutputsDeletesAnEarlierRunsFilesAlone) {
  const auto out = std::filesystem::path(::testing::TempDir()) / "ipp-prepared";
  std::filesystem::remove_all(out);
  std::filesystem::create_directories(out);
  for (const char* name : {"summary.json", "server.log", "notes.txt"}) {
    std::ofstream(out / name) << "earlier";
  }
  prepare_mission_outputs(out.string());
  EXPECT_FALSE(std::filesystem::exists(out / "summary.json"));
  EXPECT_FALSE(std::filesystem::exists(out / "server.log"));
  EXPECT_TRUE(std::filesystem::exists(out / "notes.txt")) << "not a mission's file";
  EXPECT_EQ(std::distance(std::filesystem::directory_iterator(out), {}), 1) << "nothing left over";
}

// Before the flight: a mission that could not write its results would find
// out only at the end.
TEST(MissionReport, AnOutputDirectoryThatCannotBeMadeIsToldBeforeTheFlight) {
  const auto file = std::filesystem::path(::testing::TempDir()) / "ipp-not-a-directory";
  std::ofstream(file) << "a file";
  try {
    prepare_mission_outputs((file / "results").string());
    FAIL() << "a directory inside a file";
  } catch (const CommandError& e) {
    EXPECT_EQ(std::string(e.what()).rfind("cannot create " + (file / "results").string() + ": ", 0),
              0u)
        << e.what();
  }
}

TEST(MissionReport, TheSummaryLeavesOutAnErrorTheMapNeverHad) {
  const auto out =
      std::filesystem::path(::testing::TempDir()) / ("ipp-report-" + std::to_string(::getpid()));
  std::filesystem::create_directories(out);
  MissionRecord record;
  write_mission_report(record, out.string());
  std::ifstream file(out / "summary.json");
  const auto summary = nlohmann::json::parse(file);
  EXPECT_TRUE(summary.at("mean_error_m").is_null()) << summary.dump();
  EXPECT_TRUE(summary.at("rmse_m").is_null());
  EXPECT_EQ(summary.at("explored_ratio"), 0.0);
  std::filesystem::remove_all(out);
}

}  // namespace
}  // namespace ipp::client
