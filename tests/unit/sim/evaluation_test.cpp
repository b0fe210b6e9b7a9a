#include "sim_backend/evaluation.h"

#include <gtest/gtest.h>

#include <cmath>

namespace ipp::sim {
namespace {

TEST(Evaluation, CountsObservedVolumeAndCoveredSurface) {
  const std::vector<MapSample> volume = {
      {true, true, 0.5}, {true, false, 0.0}, {false, false, 0.0}, {false, false, 0.0}};
  // Two covered points (errors 0.02 and 0.3, the latter capped at the
  // truncation 0.2), one never seen.
  const std::vector<MapSample> surface = {
      {true, true, -0.02}, {true, true, 0.3}, {false, false, 0}};
  const auto quality = evaluate_map(surface, volume, 0.2);
  EXPECT_DOUBLE_EQ(quality.explored_ratio, 0.5);
  EXPECT_DOUBLE_EQ(quality.surface_coverage, 2.0 / 3.0);
  EXPECT_DOUBLE_EQ(quality.mean_error_m.value(), (0.02 + 0.2) / 2);
  EXPECT_DOUBLE_EQ(quality.rmse_m.value(), std::sqrt((0.02 * 0.02 + 0.2 * 0.2) / 2));
  EXPECT_EQ(quality.surface_points, 3u);
  EXPECT_EQ(quality.volume_points, 4u);
}

TEST(Evaluation, AnEmptyMapScoresZeroAndHasNoErrorWithoutDividingByZero) {
  const auto quality = evaluate_map({{false, false, 0}}, {}, 0.3);
  EXPECT_EQ(quality.explored_ratio, 0.0);
  EXPECT_EQ(quality.surface_coverage, 0.0);
  EXPECT_FALSE(quality.mean_error_m.has_value()) << "no surface covered: no error, not zero";
  EXPECT_FALSE(quality.rmse_m.has_value());
}

}  // namespace
}  // namespace ipp::sim
