#include "map/obstacle_snapshot.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <vector>

#include "map/tsdf_integrator.h"
#include "support/analytic_scene.h"

namespace ipp::map {
namespace {

std::vector<VoxelState> obstacle_states(const TsdfLayer& tsdf,
                                        const std::vector<BlockIndex>& blocks) {
  std::vector<VoxelState> states;
  for (const auto& index : blocks) {
    const VoxelIndex first = VoxelGrid::first_voxel_of(index);
    for (int i = 0; i < kBlockVoxels; ++i) {
      states.push_back(tsdf.obstacle_state(first + VoxelGrid::local_of(i)));
    }
  }
  return states;
}

std::vector<VoxelState> snapshot_states(const ObstacleSnapshot& snapshot) {
  std::vector<VoxelState> states;
  for (std::size_t b = 0; b < snapshot.block_count(); ++b) {
    for (int i = 0; i < kBlockVoxels; ++i) states.push_back(snapshot.state(b, i));
  }
  return states;
}

// With surface evidence held, so that obstacle states differ from plain ones
// (a free voxel holding evidence is an obstacle).
TEST(ObstacleSnapshot, HoldsTheObstacleStatesOfTheMapWhenTakenWhateverItBecomesAfter) {
  const auto scene = testing::room_scene();
  MapConfig config;
  config.surface_evidence_frames = 2;
  TsdfLayer tsdf(config);
  TsdfIntegrator integrator;
  const auto poses = testing::room_viewpoints(8);
  for (std::size_t i = 0; i < 4; ++i) {
    integrator.integrate(scene.render(testing::test_camera(), poses[i]), tsdf);
  }
  const std::vector<BlockIndex> blocks = tsdf.block_indices();
  const std::vector<VoxelState> taken = obstacle_states(tsdf, blocks);
  const ObstacleSnapshot snapshot(tsdf);
  ASSERT_EQ(snapshot.block_count(), blocks.size());
  for (std::size_t b = 0; b < blocks.size(); ++b) {
    ASSERT_EQ(snapshot.block_index(b), blocks[b]);
  }
  EXPECT_DOUBLE_EQ(snapshot.grid().voxel_size(), tsdf.grid().voxel_size());
  const std::vector<VoxelState> held = snapshot_states(snapshot);
  EXPECT_EQ(held, taken);
  int plain_free_held = 0;
  for (std::size_t v = 0; v < held.size(); ++v) {
    const BlockIndex& block = blocks[v / kBlockVoxels];
    const VoxelIndex voxel =
        VoxelGrid::first_voxel_of(block) + VoxelGrid::local_of(static_cast<int>(v % kBlockVoxels));
    plain_free_held += held[v] == VoxelState::kOccupied && tsdf.state(voxel) == VoxelState::kFree;
  }
  EXPECT_GT(plain_free_held, 0) << "no voxel told the obstacle state from the plain one";
  for (const VoxelState state : {VoxelState::kUnknown, VoxelState::kFree, VoxelState::kOccupied}) {
    EXPECT_NE(std::count(held.begin(), held.end(), state), 0) << static_cast<int>(state);
  }

  for (std::size_t i = 4; i < poses.size(); ++i) {
    integrator.integrate(scene.render(testing::test_camera(), poses[i]), tsdf);
  }
  ASSERT_NE(obstacle_states(tsdf, blocks), taken) << "the later frames changed nothing";
  EXPECT_EQ(snapshot_states(snapshot), taken);
}

TEST(ObstacleSnapshot, OfAnEmptyMapHoldsNoBlocks) {
  const TsdfLayer tsdf{MapConfig{}};
  const ObstacleSnapshot snapshot(tsdf);
  EXPECT_EQ(snapshot.block_count(), 0u);
}

}  // namespace
}  // namespace ipp::map
