#include "planning/farthest_point_directions.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>

namespace ipp::planning {
namespace {

constexpr double kHalfElevation = 73.7 / 2.0 * std::numbers::pi / 180.0;
constexpr double kMinSpacing = 0.06;

double angle(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::atan2(a.cross(b).norm(), a.dot(b));
}

// Directions spread over the band, for coverage checks.
std::vector<Eigen::Vector3d> band_samples(int count) {
  std::mt19937 random(7);
  std::uniform_real_distribution<double> z(-std::sin(kHalfElevation), std::sin(kHalfElevation));
  std::uniform_real_distribution<double> azimuth(0.0, 2.0 * std::numbers::pi);
  std::vector<Eigen::Vector3d> samples;
  for (int i = 0; i < count; ++i) {
    const double height = z(random);
    const double r = std::sqrt(1.0 - height * height);
    const double a = azimuth(random);
    samples.emplace_back(r * std::cos(a), r * std::sin(a), height);
  }
  return samples;
}

TEST(FarthestPointDirections, UnitDirectionsInsideTheBandDownToTheLeastSpacing) {
  const auto sequence = farthest_point_directions(kHalfElevation, kMinSpacing);
  ASSERT_GT(sequence.size(), 100u);
  // About one direction per spacing squared of the band's area (4 pi sin h).
  const double band_area = 4.0 * std::numbers::pi * std::sin(kHalfElevation);
  EXPECT_GT(sequence.size(), band_area / (3.0 * kMinSpacing * kMinSpacing));
  EXPECT_LT(sequence.size(), band_area / (1.0 * kMinSpacing * kMinSpacing));
  for (const auto& d : sequence) {
    EXPECT_NEAR(d.direction.norm(), 1.0, 1e-12);
    EXPECT_LE(std::abs(std::asin(d.direction.z())), kHalfElevation + 1e-12);
    EXPECT_GE(d.spacing_rad, kMinSpacing);
  }
}

TEST(FarthestPointDirections, NoCoarserDirectionIsCloserThanTheSpacing) {
  const auto sequence = farthest_point_directions(kHalfElevation, kMinSpacing);
  for (std::size_t k = 0; k < sequence.size(); ++k) {
    const auto& d = sequence[k];
    double nearest = std::numbers::pi;
    for (std::size_t j = 0; j < sequence.size(); ++j) {
      // Directions of coarser stages were all chosen before this one.
      if (sequence[j].stage < d.stage) {
        nearest = std::min(nearest, angle(sequence[j].direction, d.direction));
      }
    }
    EXPECT_GE(nearest, d.spacing_rad - 1e-9) << k;
    if (k > 0) {
      EXPECT_GE(d.stage, sequence[k - 1].stage) << "stages run coarse to fine";
    }
  }
}

TEST(FarthestPointDirections, EveryStageLeavesNoWiderGapThanTheSpacingOfTheNext) {
  const auto sequence = farthest_point_directions(kHalfElevation, kMinSpacing);
  const auto samples = band_samples(2000);
  const int last_stage = sequence.back().stage;
  for (int stage = sequence.front().stage; stage < last_stage; ++stage) {
    // The next stage's largest spacing bounds the gaps the stages up to this
    // one leave (up to the candidates' own spacing, a few times finer).
    double next_spacing = 0.0;
    for (const auto& d : sequence) {
      if (d.stage == stage + 1) next_spacing = std::max(next_spacing, d.spacing_rad);
    }
    if (next_spacing == 0.0) continue;
    double widest_gap = 0.0;
    for (const auto& sample : samples) {
      double nearest = std::numbers::pi;
      for (const auto& d : sequence) {
        if (d.stage <= stage) nearest = std::min(nearest, angle(d.direction, sample));
      }
      widest_gap = std::max(widest_gap, nearest);
    }
    EXPECT_LE(widest_gap, next_spacing + 0.5 * kMinSpacing) << "stage " << stage;
  }
  double widest_gap = 0.0;
  for (const auto& sample : samples) {
    double nearest = std::numbers::pi;
    for (const auto& d : sequence) nearest = std::min(nearest, angle(d.direction, sample));
    widest_gap = std::max(widest_gap, nearest);
  }
  EXPECT_LE(widest_gap, 1.5 * kMinSpacing) << "the whole sequence covers the band";
}

TEST(FarthestPointDirections, NeighboursAreTheNearestOfCoarserStages) {
  const auto sequence = farthest_point_directions(kHalfElevation, kMinSpacing);
  int with_neighbours = 0;
  for (std::size_t k = 0; k < sequence.size(); ++k) {
    const auto& d = sequence[k];
    double previous = 0.0;
    for (const int n : d.neighbours) {
      if (n < 0) break;
      ASSERT_LT(static_cast<std::size_t>(n), k) << "cast before it";
      EXPECT_LT(sequence[n].stage, d.stage);
      const double a = angle(sequence[n].direction, d.direction);
      EXPECT_GE(a, previous) << "nearest first";
      EXPECT_LE(a, 3.0 * d.spacing_rad + 1e-9);
      previous = a;
    }
    with_neighbours += d.neighbours[0] >= 0;
  }
  EXPECT_GT(with_neighbours, static_cast<int>(sequence.size()) * 9 / 10);
}

TEST(FarthestPointDirections, TheSameSequenceEveryTime) {
  const auto a = farthest_point_directions(kHalfElevation, kMinSpacing);
  const auto b = farthest_point_directions(kHalfElevation, kMinSpacing);
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t k = 0; k < a.size(); ++k) {
    EXPECT_EQ(a[k].direction, b[k].direction);
    EXPECT_EQ(a[k].neighbours, b[k].neighbours);
  }
}

}  // namespace
}  // namespace ipp::planning
