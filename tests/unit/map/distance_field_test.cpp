#include "map/distance_field.h"

#include <gtest/gtest.h>

#include <random>
#include <string>
#include <tuple>

#include "map/tsdf_integrator.h"
#include "support/analytic_scene.h"

namespace ipp::map {
namespace {

using ipp::testing::look_at;
using ipp::testing::test_camera;

// Whether a voxel of the field's grid holds an obstacle, read from the TSDF's
// voxels inside it as obstacles (surface evidence counted; no clearing
// shapes).
bool holds_obstacle(const TsdfLayer& tsdf, const DistanceField& field, const VoxelIndex& voxel) {
  const int coarsening =
      static_cast<int>(std::lround(field.grid().voxel_size() / tsdf.grid().voxel_size()));
  for (int z = 0; z < coarsening; ++z) {
    for (int y = 0; y < coarsening; ++y) {
      for (int x = 0; x < coarsening; ++x) {
        const VoxelState state = tsdf.obstacle_state(voxel * coarsening + VoxelIndex(x, y, z));
        if (state == VoxelState::kOccupied ||
            (state == VoxelState::kUnknown && field.config().unknown_is_obstacle)) {
          return true;
        }
      }
    }
  }
  return false;
}

// Nearest obstacle voxel of the field's grid by exhaustive search within the
// cap.
double brute_force_distance(const TsdfLayer& tsdf, const DistanceField& field,
                            const VoxelIndex& voxel, int cap_voxels) {
  int best = cap_voxels * cap_voxels + 1;
  for (int z = -cap_voxels; z <= cap_voxels; ++z) {
    for (int y = -cap_voxels; y <= cap_voxels; ++y) {
      for (int x = -cap_voxels; x <= cap_voxels; ++x) {
        const int squared = x * x + y * y + z * z;
        if (squared < best && holds_obstacle(tsdf, field, voxel + VoxelIndex(x, y, z))) {
          best = squared;
        }
      }
    }
  }
  return std::min(std::sqrt(static_cast<double>(best)), static_cast<double>(cap_voxels)) *
         field.grid().voxel_size();
}

// A random cluttered scene seen from random poses, one frame at a time.
struct RandomWorld {
  testing::AnalyticScene scene;
  std::vector<Eigen::Isometry3d> poses;

  explicit RandomWorld(unsigned seed) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> coordinate(-3.0, 3.0);
    std::uniform_real_distribution<double> size(0.2, 1.0);
    scene.add(testing::make_floor(-1.0));
    for (int i = 0; i < 8; ++i) {
      const Eigen::Vector3d corner(coordinate(rng), coordinate(rng), coordinate(rng) / 3.0);
      scene.add(
          testing::make_box(corner, corner + Eigen::Vector3d(size(rng), size(rng), size(rng))));
      scene.add(testing::make_sphere(
          Eigen::Vector3d(coordinate(rng), coordinate(rng), coordinate(rng) / 3.0), size(rng) / 2));
    }
    for (int i = 0; i < 5; ++i) {
      const Eigen::Vector3d position(coordinate(rng) / 3.0, coordinate(rng) / 3.0, 0.5);
      const Eigen::Vector3d target(coordinate(rng), coordinate(rng), 0.0);
      poses.push_back(look_at(position, target));
    }
  }
};

// Centres of random voxels of the TSDF's allocated blocks.
std::vector<Eigen::Vector3d> random_mapped_points(const TsdfLayer& tsdf, int count, unsigned seed) {
  std::mt19937 rng(seed);
  const auto blocks = tsdf.block_indices();
  std::uniform_int_distribution<std::size_t> pick_block(0, blocks.size() - 1);
  std::uniform_int_distribution<int> pick_voxel(0, kBlockVoxels - 1);
  std::vector<Eigen::Vector3d> points;
  for (int i = 0; i < count; ++i) {
    points.push_back(tsdf.grid().centre_of(VoxelGrid::first_voxel_of(blocks[pick_block(rng)]) +
                                           VoxelGrid::local_of(pick_voxel(rng))));
  }
  return points;
}

// Never nearer than the nearest obstacle; farther only by a fraction of a
// voxel and at few voxels, where the wavefronts passed on an obstacle's
// offset that is not quite the nearest (as voxblox's do): over the random
// worlds below, at most 0.32 voxels and at 0.2 % of the voxels.
void expect_matches_brute_force(const TsdfLayer& tsdf, const DistanceField& field, unsigned seed) {
  const double voxel_size = field.grid().voxel_size();
  const int cap = static_cast<int>(std::ceil(field.config().max_distance_m / voxel_size));
  int nonzero = 0;
  int exact = 0;
  const auto points = random_mapped_points(tsdf, 200, seed);
  for (const auto& point : points) {
    const VoxelIndex voxel = field.grid().voxel_of(point);
    const double expected = brute_force_distance(tsdf, field, voxel, cap);
    const double distance = field.distance(voxel);
    EXPECT_GE(distance, expected - 1e-9) << voxel.transpose();
    EXPECT_LE(distance, expected + 0.4 * voxel_size) << voxel.transpose();
    exact += std::abs(distance - expected) < 1e-9;
    if (expected > 0) ++nonzero;
  }
  EXPECT_GE(exact, static_cast<int>(points.size()) * 97 / 100);
  EXPECT_GT(nonzero, static_cast<int>(points.size()) / 10) << "the sample should reach free space";
}

// Whether unknown space is an obstacle, the TSDF's voxel size (the field's
// is 0.1 m), and the frames of surface evidence that hold a voxel an
// obstacle (0: none).
class DistanceFieldTest : public ::testing::TestWithParam<std::tuple<bool, double, int>> {};

TEST_P(DistanceFieldTest, MatchesBruteForceAfterEveryFrame) {
  const auto [unknown_is_obstacle, tsdf_voxel_size, evidence_frames] = GetParam();
  for (unsigned seed : {1u, 2u}) {
    RandomWorld world(seed);
    MapConfig config;
    config.voxel_size_m = tsdf_voxel_size;
    config.surface_evidence_frames = evidence_frames;
    TsdfLayer tsdf(config);
    DistanceField field(
        tsdf,
        {.max_distance_m = 0.8, .unknown_is_obstacle = unknown_is_obstacle, .voxel_size_m = 0.1});
    ASSERT_NEAR(field.grid().voxel_size(), 0.1, 1e-12);
    TsdfIntegrator integrator;
    for (const auto& pose : world.poses) {
      const auto result = integrator.integrate(world.scene.render(test_camera(80, 60), pose), tsdf);
      field.update(result.new_blocks, result.state_changes);
      expect_matches_brute_force(tsdf, field, seed);
    }
  }
}

INSTANTIATE_TEST_SUITE_P(
    ObstacleKindsAndResolutions, DistanceFieldTest,
    ::testing::Combine(::testing::Bool(), ::testing::Values(0.1, 0.05), ::testing::Values(0, 2)),
    [](const auto& info) {
      return std::string(std::get<0>(info.param) ? "UnknownAndOccupied" : "OccupiedOnly") +
             (std::get<1>(info.param) == 0.1 ? "AtTsdfVoxels" : "OverTwoTsdfVoxels") +
             (std::get<2>(info.param) > 0 ? "HeldBySurfaceEvidence" : "");
    });

TEST(DistanceField, EachUpdateRecordsABoxHoldingEveryDistanceItChanged) {
  // Unknown space an obstacle or not; field voxels of the TSDF's size, or
  // twice it.
  for (const auto& [unknown_is_obstacle, field_voxel_m] :
       {std::pair(true, 0.1), std::pair(false, 0.1), std::pair(true, 0.2)}) {
    SCOPED_TRACE(std::string(unknown_is_obstacle ? "unknown is obstacle" : "occupied only") +
                 ", field voxel " + std::to_string(field_voxel_m));
    RandomWorld world(3);
    TsdfLayer tsdf(MapConfig{});
    DistanceField field(tsdf, {.max_distance_m = 0.8,
                               .unknown_is_obstacle = unknown_is_obstacle,
                               .voxel_size_m = field_voxel_m});
    // Every field voxel within 6 m of the world's centre, well past what
    // the frames see.
    const int side = static_cast<int>(std::lround(6.0 / field_voxel_m));
    std::vector<VoxelIndex> voxels;
    for (int z = -side / 2; z < side / 2; ++z) {
      for (int y = -side; y < side; ++y) {
        for (int x = -side; x < side; ++x) voxels.emplace_back(x, y, z);
      }
    }
    const auto record_distances = [&] {
      std::vector<double> distances;
      for (const auto& voxel : voxels) distances.push_back(field.distance(voxel));
      return distances;
    };
    const double half = field.grid().voxel_size() / 2.0;
    std::size_t changed_outside = 0;
    std::size_t changed_inside = 0;
    const auto count_changes = [&](const std::vector<double>& before, uint64_t seen) {
      ASSERT_EQ(field.changes().latest(), seen + 1);
      const auto changed = field.changes().since(seen);
      ASSERT_TRUE(changed.has_value());
      for (std::size_t i = 0; i < voxels.size(); ++i) {
        if (field.distance(voxels[i]) == before[i]) continue;
        // Any point of the voxel reads its distance.
        const Eigen::Vector3d centre = field.grid().centre_of(voxels[i]);
        const bool inside = changed->contains(centre - Eigen::Vector3d::Constant(half)) &&
                            changed->contains(centre + Eigen::Vector3d::Constant(half));
        changed_inside += inside;
        changed_outside += !inside;
      }
    };
    TsdfIntegrator integrator;
    for (const auto& pose : world.poses) {
      const auto before = record_distances();
      const uint64_t seen = field.changes().latest();
      const auto result = integrator.integrate(world.scene.render(test_camera(80, 60), pose), tsdf);
      field.update(result.new_blocks, result.state_changes);
      count_changes(before, seen);
      // And a clearing where the vehicle is.
      const auto before_clearing = record_distances();
      field.add_clearing_sphere(pose.translation(), 0.7);
      count_changes(before_clearing, seen + 1);
    }
    EXPECT_EQ(changed_outside, 0u);
    EXPECT_GT(changed_inside, 1000u) << "the frames changed the field";
  }
}

TEST(ChangeHistory, UpdatesSinceOneSeenAddUpUntilTheyAreNoLongerKept) {
  ChangeHistory history;
  EXPECT_EQ(history.latest(), 0u);
  EXPECT_TRUE(history.since(0)->isEmpty());
  history.record(Eigen::AlignedBox3d(Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(1, 1, 1)));
  history.record(Eigen::AlignedBox3d());  // an update that changed nothing
  history.record(Eigen::AlignedBox3d(Eigen::Vector3d(2, 0, 0), Eigen::Vector3d(3, 1, 1)));
  EXPECT_EQ(history.latest(), 3u);
  EXPECT_TRUE(history.since(3)->isEmpty());
  EXPECT_TRUE(history.since(1)->isApprox(
      Eigen::AlignedBox3d(Eigen::Vector3d(2, 0, 0), Eigen::Vector3d(3, 1, 1))));
  EXPECT_TRUE(history.since(0)->isApprox(
      Eigen::AlignedBox3d(Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(3, 1, 1))));
  for (std::size_t i = 0; i < ChangeHistory::kKept; ++i) history.record(Eigen::AlignedBox3d());
  EXPECT_FALSE(history.since(0).has_value()) << "the first boxes are gone";
  EXPECT_TRUE(history.since(3)->isEmpty());
}

TEST(DistanceField, CoarserFieldStaysWithinAVoxelDiagonalOfTheFullResolutionOne) {
  RandomWorld world(4);
  MapConfig config;
  config.voxel_size_m = 0.05;
  TsdfLayer tsdf(config);
  DistanceField fine(tsdf, {.max_distance_m = 0.8, .voxel_size_m = 0.05});
  DistanceField coarse(tsdf, {.max_distance_m = 0.8, .voxel_size_m = 0.1});
  // A requested size between multiples rounds down.
  DistanceField rounded(tsdf, {.max_distance_m = 0.8, .voxel_size_m = 0.149});
  EXPECT_NEAR(rounded.grid().voxel_size(), 0.1, 1e-12);
  TsdfIntegrator integrator;
  for (const auto& pose : world.poses) {
    const auto result = integrator.integrate(world.scene.render(test_camera(80, 60), pose), tsdf);
    fine.update(result.new_blocks, result.state_changes);
    coarse.update(result.new_blocks, result.state_changes);
  }
  const double diagonal = std::sqrt(3.0) * 0.1;
  for (const auto& point : random_mapped_points(tsdf, 2000, 5)) {
    EXPECT_NEAR(coarse.distance(point), fine.distance(point), diagonal) << point.transpose();
  }
}

TEST(DistanceField, RemovedObstaclesAreForgotten) {
  // A wall seen, then seen through (the wall is gone): distances grow again.
  testing::AnalyticScene wall;
  wall.add(testing::make_box({2.0, -5, -5}, {2.3, 5, 5}));
  const testing::AnalyticScene empty;
  TsdfLayer tsdf(MapConfig{});
  DistanceField field(tsdf, {.max_distance_m = 1.0, .unknown_is_obstacle = false});
  TsdfIntegrator integrator;
  const auto pose = look_at({0, 0, 0}, {1, 0, 0});
  auto result = integrator.integrate(wall.render(test_camera(80, 60), pose), tsdf);
  field.update(result.new_blocks, result.state_changes);
  EXPECT_NEAR(field.distance(Eigen::Vector3d(1.45, 0, 0)), 0.5, 0.1);
  for (int i = 0; i < 30; ++i) {
    result = integrator.integrate(empty.render(test_camera(80, 60), pose), tsdf);
    field.update(result.new_blocks, result.state_changes);
  }
  EXPECT_EQ(tsdf.at({2.05, 0, 0}).state, VoxelState::kFree);
  EXPECT_NEAR(field.distance(Eigen::Vector3d(1.45, 0, 0)), 1.0, 1e-9);
  expect_matches_brute_force(tsdf, field, 3);
}

TEST(DistanceField, ClearingSphereFreesUnknownSpaceAroundTheStart) {
  TsdfLayer tsdf(MapConfig{});
  DistanceField field(tsdf, {.max_distance_m = 2.0, .unknown_is_obstacle = true});
  EXPECT_EQ(field.distance(Eigen::Vector3d(0, 0, 1)), 0.0) << "unknown space is an obstacle";
  field.add_clearing_sphere({0, 0, 1}, 1.5);
  EXPECT_NEAR(field.distance(Eigen::Vector3d(0.05, 0.05, 1.05)), 1.5, 0.15);
  EXPECT_NEAR(field.distance(Eigen::Vector3d(0.75, 0.05, 1.05)), 0.8, 0.15);
  EXPECT_EQ(field.distance(Eigen::Vector3d(2.0, 0, 1)), 0.0);
}

TEST(DistanceField, ACountOfTheBlocksAClearingWouldAddMatchesWhatItAdds) {
  TsdfLayer tsdf(MapConfig{});
  DistanceField field(tsdf, {.max_distance_m = 2.0, .unknown_is_obstacle = true});
  for (const Eigen::Vector3d& centre :
       {Eigen::Vector3d(0, 0, 1), Eigen::Vector3d(0.9, 0.2, 1.0), Eigen::Vector3d(5, -3, 2)}) {
    const std::size_t counted =
        field.blocks_new_to_clearing(centre, Eigen::Vector3d::Constant(1.2));
    const std::size_t before = field.block_count();
    field.add_clearing_sphere(centre, 1.2);
    EXPECT_EQ(field.block_count() - before, counted) << centre.transpose();
    EXPECT_EQ(field.blocks_new_to_clearing(centre, Eigen::Vector3d::Constant(1.2)), 0u);
  }
  const Eigen::Vector3d start(-8, 8, 1.5);
  const Eigen::Vector3d cylinder(2.0, 2.0, 1.2);
  const std::size_t counted = field.blocks_new_to_clearing(start, cylinder);
  EXPECT_GT(counted, 0u);
  const std::size_t before = field.block_count();
  field.add_clearing_cylinder(start, cylinder.x(), cylinder.z());
  EXPECT_EQ(field.block_count() - before, counted);
}

TEST(DistanceField, ClearingCylinderIsWideButNoTallerThanAsked) {
  TsdfLayer tsdf(MapConfig{});
  DistanceField field(tsdf, {.max_distance_m = 2.0, .unknown_is_obstacle = true});
  field.add_clearing_cylinder({0, 0, 1.5}, 2.0, 1.2);
  // Nearest obstacle from the axis: the cap 1.2 m below or above.
  EXPECT_NEAR(field.distance(Eigen::Vector3d(0.05, 0.05, 1.55)), 1.2, 0.1);
  // Off the axis, the wall of the cylinder comes first.
  EXPECT_NEAR(field.distance(Eigen::Vector3d(1.55, 0.05, 1.55)), 0.5, 0.1);
  EXPECT_EQ(field.distance(Eigen::Vector3d(0, 0, 0.2)), 0.0) << "below the cylinder stays unknown";
  EXPECT_GT(field.distance(Eigen::Vector3d(0, 0, 0.4)), 0.0);
}

}  // namespace
}  // namespace ipp::map
