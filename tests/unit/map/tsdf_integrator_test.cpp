#include "map/tsdf_integrator.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "support/analytic_scene.h"

namespace ipp::map {
namespace {

using ipp::testing::look_at;
using ipp::testing::room_scene;
using ipp::testing::room_viewpoints;
using ipp::testing::test_camera;

TsdfLayer integrated_room(const MapConfig& config, int views = 12) {
  const auto scene = room_scene();
  TsdfLayer layer(config);
  TsdfIntegrator integrator;
  for (const auto& pose : room_viewpoints(views)) {
    integrator.integrate(scene.render(test_camera(), pose), layer);
  }
  return layer;
}

// Mean |TSDF| at the surface points the poses see.
double mean_surface_error(const testing::AnalyticScene& scene, const TsdfLayer& layer,
                          const std::vector<Eigen::Isometry3d>& poses, int* observed) {
  double total = 0.0;
  *observed = 0;
  for (const auto& point : scene.sample_visible_surfaces(20000, 1, test_camera(), poses)) {
    const auto distance = layer.interpolated_distance(point);
    if (!distance) continue;
    total += std::abs(*distance);
    ++*observed;
  }
  return total / std::max(*observed, 1);
}

TEST(TsdfIntegrator, SurfaceErrorIsBelowATenthOfAVoxelWithoutNoise) {
  // A wall seen head-on and at up to 75 degrees incidence.
  for (const double angle : {0.0, 0.4, 0.8, 1.3}) {
    testing::AnalyticScene scene;
    scene.add(testing::make_box({2.0, -6, -6}, {3.0, 6, 6}));
    TsdfLayer layer(MapConfig{});
    std::vector<Eigen::Isometry3d> poses;
    for (const double offset : {-0.3, 0.0, 0.3}) {
      poses.push_back(look_at({0, offset, 0}, {std::cos(angle), offset + std::sin(angle), 0.2}));
      TsdfIntegrator().integrate(scene.render(test_camera(), poses.back()), layer);
    }
    int observed = 0;
    const double error = mean_surface_error(scene, layer, poses, &observed);
    ASSERT_GT(observed, 200) << angle;
    EXPECT_LT(error, 0.1 * MapConfig{}.voxel_size_m) << "incidence " << angle;
  }
}

TEST(TsdfIntegrator, SurfaceErrorInAClutteredRoomStaysWithinAQuarterOfAVoxel) {
  // Edges, a sphere and surfaces seen only at grazing angles: distances
  // next to them are bounds (a ray passing an edge, or seen through a corner),
  // which leaves a bias there (measured 0.196 voxel).
  MapConfig config;
  const auto layer = integrated_room(config);
  int observed = 0;
  const double error = mean_surface_error(room_scene(), layer, room_viewpoints(12), &observed);
  ASSERT_GT(observed, 2000);
  EXPECT_LT(error, 0.25 * config.voxel_size_m);
}

TEST(TsdfIntegrator, ClassifiesFreeOccupiedAndUnknown) {
  MapConfig config;
  const auto layer = integrated_room(config);
  const auto scene = room_scene();
  // In the open middle of the room, seen from every side: free.
  EXPECT_EQ(layer.at({-0.5, -1.0, 1.5}).state, VoxelState::kFree);
  EXPECT_EQ(layer.at({0.0, 0.0, 1.0}).state, VoxelState::kFree);
  // Just under the floor's surface: occupied.
  EXPECT_EQ(layer.at({0.0, 0.0, -0.05}).state, VoxelState::kOccupied);
  // Beyond the walls, never seen: unknown.
  EXPECT_EQ(layer.at({8.0, 0.0, 1.0}).state, VoxelState::kUnknown);
  EXPECT_EQ(layer.at({0.0, 0.0, -2.0}).state, VoxelState::kUnknown);
  // Inside the box (1.2 x 1.0 x 1.3 m), deeper than the truncation: unknown.
  EXPECT_EQ(layer.at({1.6, 1.5, 0.5}).state, VoxelState::kUnknown);

  // Every observed voxel agrees with the scene: no free voxel inside a solid
  // (and hardly any with the surface through it), occupied voxels inside a
  // solid or within the truncation band of a surface.
  int free_voxels = 0;
  int free_on_surface = 0;
  int occupied_voxels = 0;
  for (const auto& index : layer.block_indices()) {
    const VoxelIndex first = VoxelGrid::first_voxel_of(index);
    for (int i = 0; i < kBlockVoxels; i += 7) {
      const VoxelIndex voxel = first + VoxelGrid::local_of(i);
      const auto sample = layer.voxel(voxel);
      const Eigen::Vector3d centre = layer.grid().centre_of(voxel);
      if (sample.state == VoxelState::kFree) {
        EXPECT_FALSE(scene.inside_solid(centre)) << centre.transpose();
        ++free_voxels;
        free_on_surface += scene.surface_distance(centre) < 0.5 * config.voxel_size_m - 1e-6;
      } else if (sample.state == VoxelState::kOccupied) {
        EXPECT_TRUE(scene.inside_solid(centre) ||
                    scene.surface_distance(centre) <
                        config.truncation_distance_m() + config.voxel_size_m)
            << centre.transpose();
        ++occupied_voxels;
      }
    }
  }
  EXPECT_GT(free_voxels, 10000);
  EXPECT_GT(occupied_voxels, 1000);
  EXPECT_LT(free_on_surface, free_voxels / 100);
}

TEST(TsdfIntegrator, QuadraticWeightOfOneFrame) {
  // A wall 2 m ahead: voxels at the surface get weight 1/2^2 from one frame.
  testing::AnalyticScene scene;
  scene.add(testing::make_box({2.0, -5, -5}, {2.5, 5, 5}));
  TsdfLayer layer(MapConfig{});
  const auto pose = look_at({0, 0, 0}, {1, 0, 0});
  TsdfIntegrator().integrate(scene.render(test_camera(), pose), layer);
  // The voxel centre 5 cm in front: weight 1/z^2.
  const auto sample = layer.at({1.95, 0.02, 0.02});
  EXPECT_NEAR(sample.weight, 1.0 / 4.0, 1e-4);
  EXPECT_NEAR(sample.distance_m, 0.05, 1e-3);
  // Free space in front: distance clamped at the truncation.
  const auto free = layer.at({1.0, 0.0, 0.0});
  EXPECT_EQ(free.state, VoxelState::kFree);
  EXPECT_NEAR(free.distance_m, layer.truncation_m(), 1e-3);
}

TEST(TsdfIntegrator, InvalidPixelsAreIgnoredAndMissesCarveFreeSpace) {
  const auto camera = test_camera();
  const auto pose = look_at({0, 0, 0}, {1, 0, 0});
  DepthFrame frame;
  frame.camera = camera;
  frame.world_from_camera = pose;
  frame.depth_m.assign(static_cast<std::size_t>(camera.width) * camera.height, NAN);
  TsdfLayer layer(MapConfig{});
  TsdfIntegrator integrator;
  auto result = integrator.integrate(frame, layer);
  EXPECT_EQ(result.voxels_updated, 0u) << "NaN pixels carry no information";
  EXPECT_EQ(layer.block_count(), 0u);

  frame.depth_m.assign(frame.depth_m.size(), 0.05f);  // below min range
  EXPECT_EQ(integrator.integrate(frame, layer).voxels_updated, 0u);

  frame.depth_m.assign(frame.depth_m.size(), INFINITY);  // nothing within range
  result = integrator.integrate(frame, layer);
  EXPECT_GT(result.voxels_updated, 0u);
  EXPECT_EQ(layer.at({4.5, 0.0, 0.0}).state, VoxelState::kFree);
  EXPECT_EQ(layer.at({5.5, 0.0, 0.0}).state, VoxelState::kUnknown) << "carved beyond max range";

  TsdfLayer beyond(MapConfig{});
  frame.depth_m.assign(frame.depth_m.size(), 7.0f);  // beyond range: the same as a miss
  integrator.integrate(frame, beyond);
  EXPECT_EQ(beyond.at({4.5, 0.0, 0.0}).state, VoxelState::kFree);
  EXPECT_EQ(beyond.at({5.5, 0.0, 0.0}).state, VoxelState::kUnknown);
}

TEST(TsdfIntegrator, WithoutCarvingOnlyTheTruncationBandIsUpdated) {
  testing::AnalyticScene scene;
  scene.add(testing::make_box({3.0, -5, -5}, {3.5, 5, 5}));
  MapConfig config;
  config.free_space_carving = false;
  TsdfLayer layer(config);
  TsdfIntegrator().integrate(scene.render(test_camera(), look_at({0, 0, 0}, {1, 0, 0})), layer);
  EXPECT_EQ(layer.at({1.0, 0.0, 0.0}).state, VoxelState::kUnknown);
  EXPECT_NE(layer.at({2.95, 0.0, 0.0}).state, VoxelState::kUnknown);
}

struct ColumnStates {
  int free = 0;
  int occupied = 0;
};

// A 2 cm post in one corner of a column of 10 cm voxels, above a floor, seen
// from sixteen sides 3 m away and from above: most rays through the voxels'
// centres pass the post and reach the floor, and carve the column unless the
// guard holds. The column's lowest voxel lies within the floor's truncation
// band, where the floor's distance rules either way, and is left out.
ColumnStates post_column_after_views(bool guard, int* free_voxels) {
  testing::AnalyticScene scene;
  scene.add(testing::make_floor(0.0));
  scene.add(testing::make_box({2.0, 0.0, 0.0}, {2.02, 0.02, 1.6}));
  MapConfig config;
  config.guard_thin_structures = guard;
  TsdfLayer layer(config);
  TsdfIntegrator integrator;
  const Eigen::Vector3d post(2.01, 0.01, 0.8);
  for (int i = 0; i < 16; ++i) {
    const double angle = i * std::numbers::pi / 8.0;
    const Eigen::Vector3d position =
        post + Eigen::Vector3d(3.0 * std::cos(angle), 3.0 * std::sin(angle), 1.4);
    integrator.integrate(scene.render(test_camera(640, 480), look_at(position, post)), layer);
  }
  ColumnStates column;
  for (int k = 2; k < 16; ++k) {
    const VoxelState state = layer.voxel(VoxelIndex(20, 0, k)).state;
    column.free += state == VoxelState::kFree;
    column.occupied += state == VoxelState::kOccupied;
  }
  *free_voxels = 0;
  for (const auto& index : layer.block_indices()) {
    const VoxelIndex first = VoxelGrid::first_voxel_of(index);
    for (int i = 0; i < kBlockVoxels; ++i) {
      *free_voxels += layer.voxel(first + VoxelGrid::local_of(i)).state == VoxelState::kFree;
    }
  }
  return column;
}

TEST(TsdfIntegrator, CarvingKeepsStructuresThinnerThanAVoxel) {
  int free_guarded = 0;
  int free_unguarded = 0;
  const ColumnStates guarded = post_column_after_views(true, &free_guarded);
  const ColumnStates unguarded = post_column_after_views(false, &free_unguarded);
  EXPECT_EQ(guarded.free, 0) << "no voxel holding the post may become traversable";
  EXPECT_GT(guarded.occupied, 10);
  EXPECT_GT(unguarded.free, 10) << "without the guard, rays passing the post carve it";
  // The guard costs only the voxels next to silhouettes.
  EXPECT_GT(free_guarded, 0.9 * free_unguarded);
}

TEST(TsdfIntegrator, WeightIsCapped) {
  testing::AnalyticScene scene;
  scene.add(testing::make_box({0.5, -5, -5}, {1.0, 5, 5}));
  MapConfig config;
  config.max_weight = 10.0;
  TsdfLayer layer(config);
  const auto frame = scene.render(test_camera(), look_at({0, 0, 0}, {1, 0, 0}));
  for (int i = 0; i < 5; ++i) TsdfIntegrator().integrate(frame, layer);  // 5 x 1/0.5^2 = 20
  EXPECT_FLOAT_EQ(layer.at({0.45, 0.0, 0.0}).weight, 10.0f);
}

TEST(TsdfIntegrator, SameFramesGiveTheSameMap) {
  const auto a = integrated_room(MapConfig{}, 4);
  const auto b = integrated_room(MapConfig{}, 4);
  ASSERT_EQ(a.block_count(), b.block_count());
  for (const auto& index : a.block_indices()) {
    const auto* x = a.block(index);
    const auto* y = b.block(index);
    ASSERT_NE(y, nullptr);
    for (int i = 0; i < kBlockVoxels; ++i) {
      ASSERT_EQ(x->distance(i), y->distance(i));
      ASSERT_EQ(x->weight(i), y->weight(i));
    }
  }
}

TEST(TsdfLayer, MemoryIsAtMostEightBytesPerVoxel) {
  const auto layer = integrated_room(MapConfig{}, 4);
  ASSERT_GT(layer.block_count(), 0u);
  const double per_voxel =
      static_cast<double>(layer.bytes()) / (layer.block_count() * kBlockVoxels);
  EXPECT_LE(per_voxel, 8.0);
  EXPECT_GE(per_voxel, TsdfBlock::bytes_per_voxel());
}

TEST(DepthDecoding, Float32AndUint16) {
  const float floats[] = {1.5f, 0.0f, NAN, -2.0f, INFINITY, 7.25f};
  const auto depth = decode_depth(std::string_view(reinterpret_cast<const char*>(floats), 24),
                                  DepthEncoding::kFloat32Metres, 3, 2);
  EXPECT_FLOAT_EQ(depth[0], 1.5f);
  EXPECT_TRUE(std::isnan(depth[1]));
  EXPECT_TRUE(std::isnan(depth[2]));
  EXPECT_TRUE(std::isnan(depth[3]));
  EXPECT_TRUE(std::isinf(depth[4]));
  EXPECT_FLOAT_EQ(depth[5], 7.25f);

  const uint16_t millimetres[] = {1500, 0, 65535, 1};
  const auto decoded = decode_depth(std::string_view(reinterpret_cast<const char*>(millimetres), 8),
                                    DepthEncoding::kUint16Millimetres, 2, 2);
  EXPECT_FLOAT_EQ(decoded[0], 1.5f);
  EXPECT_TRUE(std::isnan(decoded[1]));
  EXPECT_FLOAT_EQ(decoded[2], 65.535f);
  EXPECT_FLOAT_EQ(decoded[3], 0.001f);

  EXPECT_THROW(decode_depth("abc", DepthEncoding::kFloat32Metres, 1, 1), std::invalid_argument);
}

}  // namespace
}  // namespace ipp::map
