#include "map/occupancy_layer.h"

#include <gtest/gtest.h>

#include <sstream>

#include "map/tsdf_integrator.h"
#include "support/analytic_scene.h"

namespace ipp::map {
namespace {

TEST(OccupancyLayer, AgreesWithTheTsdfOnTheSameFrames) {
  const auto scene = testing::room_scene();
  MapConfig config;
  TsdfLayer tsdf(config);
  OccupancyLayer octomap(config.voxel_size_m, config.free_space_carving,
                         config.truncation_distance_m());
  TsdfIntegrator integrator;
  for (const auto& pose : testing::room_viewpoints(8)) {
    const auto frame = scene.render(testing::test_camera(), pose);
    integrator.integrate(frame, tsdf);
    octomap.integrate(frame);
  }
  int both_known = 0;
  int agree = 0;
  for (const auto& index : tsdf.block_indices()) {
    const VoxelIndex first = VoxelGrid::first_voxel_of(index);
    for (int i = 0; i < kBlockVoxels; i += 5) {
      const VoxelIndex voxel = first + VoxelGrid::local_of(i);
      const auto state = tsdf.state(voxel);
      if (state == VoxelState::kUnknown) continue;
      const Eigen::Vector3d centre = tsdf.grid().centre_of(voxel);
      const auto* node = octomap.tree().search(centre.x(), centre.y(), centre.z());
      if (node == nullptr) continue;
      ++both_known;
      const bool occupied = octomap.tree().isNodeOccupied(node);
      // The TSDF counts a band behind the surface as occupied; OctoMap only
      // the voxels holding end points: compare where the TSDF is sure.
      if (state == VoxelState::kFree) {
        agree += !occupied;
      } else {
        agree += occupied || scene.surface_distance(centre) > 0.5 * config.voxel_size_m;
      }
    }
  }
  ASSERT_GT(both_known, 5000);
  EXPECT_GE(static_cast<double>(agree) / both_known, 0.95);
}

TEST(OccupancyLayer, AVoxelHitInAFrameIsOccupiedByItsHitWhateverPassesThroughIt) {
  // A box against nothing: rays beside its outline pass out of range through
  // the corners of voxels that rays on it end in. OctoMap lets a scan's hit
  // win over its misses in a voxel; a frame must keep that rule.
  testing::AnalyticScene scene;
  scene.add(testing::make_box({2.03, -0.57, 0.93}, {2.43, 0.63, 2.13}));
  OccupancyLayer octomap(0.1, true, 0.3);
  const auto camera = testing::test_camera();
  const Eigen::Vector3d position(0.0, 0.1, 1.5);
  const auto frame = scene.render(camera, testing::look_at(position, {2.0, 0.13, 1.47}));
  octomap.integrate(frame);
  const auto& tree = octomap.tree();
  const float hit = tree.getProbHitLog();
  int hit_voxels = 0;
  for (int v = 0; v < camera.height; ++v) {
    for (int u = 0; u < camera.width; ++u) {
      const float depth = frame.depth_m[static_cast<std::size_t>(v) * camera.width + u];
      if (!(depth >= camera.min_range_m && depth <= camera.max_range_m)) continue;
      const Eigen::Vector3d ray((u + 0.5 - camera.cx) / camera.fx,
                                (v + 0.5 - camera.cy) / camera.fy, 1.0);
      const Eigen::Vector3d p = frame.world_from_camera * (ray * depth);
      // As the layer inserts it.
      const auto* node = tree.search(octomap::point3d(
          static_cast<float>(p.x()), static_cast<float>(p.y()), static_cast<float>(p.z())));
      ASSERT_NE(node, nullptr);
      ASSERT_FLOAT_EQ(node->getLogOdds(), hit) << p.transpose();
      ++hit_voxels;
    }
  }
  EXPECT_GT(hit_voxels, 1000);
}

TEST(OccupancyLayer, ConvertsTheTsdfVoxelForVoxel) {
  const auto scene = testing::room_scene();
  MapConfig config;
  TsdfLayer tsdf(config);
  TsdfIntegrator integrator;
  for (const auto& pose : testing::room_viewpoints(4)) {
    integrator.integrate(scene.render(testing::test_camera(), pose), tsdf);
  }
  const auto converted = OccupancyLayer::from_obstacles(ObstacleSnapshot(tsdf));
  ASSERT_TRUE(converted.has_value());
  const OccupancyLayer& layer = *converted;
  int known = 0;
  for (const auto& index : tsdf.block_indices()) {
    const VoxelIndex first = VoxelGrid::first_voxel_of(index);
    for (int i = 0; i < kBlockVoxels; i += 7) {
      const VoxelIndex voxel = first + VoxelGrid::local_of(i);
      const Eigen::Vector3d centre = tsdf.grid().centre_of(voxel);
      const auto state = tsdf.obstacle_state(voxel);
      if (state == VoxelState::kUnknown) continue;
      ++known;
      const auto* node = layer.tree().search(centre.x(), centre.y(), centre.z());
      ASSERT_NE(node, nullptr) << centre.transpose();
      EXPECT_EQ(layer.tree().isNodeOccupied(node), state == VoxelState::kOccupied)
          << centre.transpose();
    }
  }
  EXPECT_GT(known, 5000);
  octomap::OcTree pruned(layer.tree());
  pruned.prune();
  EXPECT_EQ(pruned.getNumLeafNodes(), layer.tree().getNumLeafNodes()) << "pruned already";
}

TEST(OccupancyLayer, AConversionAskedToStopGivesNoTree) {
  const auto scene = testing::room_scene();
  TsdfLayer tsdf(MapConfig{});
  TsdfIntegrator integrator;
  for (const auto& pose : testing::room_viewpoints(4)) {
    integrator.integrate(scene.render(testing::test_camera(), pose), tsdf);
  }
  const ObstacleSnapshot obstacles(tsdf);
  ASSERT_GT(obstacles.block_count(), kBlocksBetweenStopChecks);
  int questions = 0;
  EXPECT_FALSE(OccupancyLayer::from_obstacles(obstacles, [&questions] {
                 return ++questions > 1;
               }).has_value());
  EXPECT_EQ(questions, 2) << "asked after each batch, and stopped at the first yes";
  questions = 0;
  EXPECT_TRUE(OccupancyLayer::from_obstacles(obstacles, [&questions] {
                ++questions;
                return false;
              }).has_value());
  EXPECT_EQ(questions,
            static_cast<int>((obstacles.block_count() - 1) / kBlocksBetweenStopChecks + 2))
      << "once per batch, and once before the inner nodes";
}

// Without carving, as in the TSDF, rays leave the space they pass through
// alone: only the voxels they end in go in, occupied.
TEST(OccupancyLayer, RaysCarveFreeSpaceOnlyWhereTheMapCarvesIt) {
  const auto scene = testing::room_scene();
  const auto frame = scene.render(testing::test_camera(), testing::room_viewpoints(1)[0]);
  OccupancyLayer carving(0.1, true, 0.3);
  OccupancyLayer not_carving(0.1, false, 0.3);
  carving.integrate(frame);
  not_carving.integrate(frame);
  std::size_t occupied = 0;
  for (auto leaf = not_carving.tree().begin_leafs(); leaf != not_carving.tree().end_leafs();
       ++leaf) {
    EXPECT_TRUE(not_carving.tree().isNodeOccupied(*leaf));
    const auto* same = carving.tree().search(leaf.getKey());
    ASSERT_NE(same, nullptr);
    EXPECT_TRUE(carving.tree().isNodeOccupied(same)) << "a voxel rays end in";
    ++occupied;
  }
  EXPECT_GT(occupied, 1000u);
  EXPECT_GT(carving.tree().getNumLeafNodes(), 2 * occupied) << "free space along the rays";
  EXPECT_LT(not_carving.bytes(), carving.bytes());
  EXPECT_GE(carving.bytes(), carving.tree().size() * carving.tree().memoryUsageNode());
}

TEST(OccupancyLayer, AMissIsFreeOnlyAsFarAsTheTsdfCarvesIt) {
  const auto camera = testing::test_camera();
  DepthFrame frame;
  frame.camera = camera;
  frame.world_from_camera = testing::look_at({0, 0, 0}, {1, 0, 0});
  frame.depth_m.assign(static_cast<std::size_t>(camera.width) * camera.height, INFINITY);
  MapConfig config;
  TsdfLayer tsdf(config);
  TsdfIntegrator().integrate(frame, tsdf);
  OccupancyLayer octomap(config.voxel_size_m, true, config.truncation_distance_m());
  octomap.integrate(frame);
  // Voxel centres either side of the depth the TSDF carves to (4.7 m).
  for (const double x : {4.65, 4.75, 4.85}) {
    const Eigen::Vector3d centre(x, 0.05, 0.05);
    const auto* node = octomap.tree().search(centre.x(), centre.y(), centre.z());
    const bool free = node != nullptr && !octomap.tree().isNodeOccupied(node);
    EXPECT_EQ(free, tsdf.at(centre).state == VoxelState::kFree) << centre.transpose();
    EXPECT_TRUE(node == nullptr || free) << "a miss occupies nothing";
  }
}

// Nor nearer than the camera's minimum range, which the TSDF leaves alone.
TEST(OccupancyLayer, NothingNearerThanTheMinimumRangeIsFree) {
  auto camera = testing::test_camera();
  camera.min_range_m = 0.5;
  testing::AnalyticScene scene;
  scene.add(testing::make_box({3.0, -5, -5}, {3.5, 5, 5}));
  const DepthFrame frame = scene.render(camera, testing::look_at({0, 0, 0}, {1, 0, 0}));
  MapConfig config;
  TsdfLayer tsdf(config);
  TsdfIntegrator().integrate(frame, tsdf);
  OccupancyLayer octomap(config.voxel_size_m, true, config.truncation_distance_m());
  octomap.integrate(frame);
  for (const double x : {0.15, 0.35, 0.45, 0.55, 1.05, 2.05}) {
    const Eigen::Vector3d centre(x, 0.05, 0.05);
    const auto* node = octomap.tree().search(centre.x(), centre.y(), centre.z());
    const bool free = node != nullptr && !octomap.tree().isNodeOccupied(node);
    EXPECT_EQ(free, tsdf.at(centre).state == VoxelState::kFree) << centre.transpose();
    EXPECT_EQ(free, x > 0.5) << centre.transpose();
  }
}

TEST(OccupancyLayer, SerialisesFilesOctomapReadsBack) {
  const auto scene = testing::room_scene();
  OccupancyLayer layer(0.1, true, 0.3);
  layer.integrate(scene.render(testing::test_camera(), testing::room_viewpoints(1)[0]));
  const std::size_t leaves = layer.tree().getNumLeafNodes();
  ASSERT_GT(leaves, 0u);

  std::istringstream bt(layer.serialise(OctomapFormat::kBinary));
  octomap::OcTree binary(0.1);
  ASSERT_TRUE(binary.readBinary(bt));
  EXPECT_GT(binary.getNumLeafNodes(), 0u);
  EXPECT_EQ(layer.tree().getNumLeafNodes(), leaves) << "writing must not prune the live tree";

  std::istringstream ot(layer.serialise(OctomapFormat::kFull));
  std::unique_ptr<octomap::AbstractOcTree> full(octomap::AbstractOcTree::read(ot));
  ASSERT_NE(full, nullptr);
  EXPECT_EQ(full->getTreeType(), "OcTree");
  EXPECT_EQ(full->size(), layer.tree().size());
}

}  // namespace
}  // namespace ipp::map
