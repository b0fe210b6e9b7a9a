#include "map/tsdf_integrator.h"

#include <gtest/gtest.h>

#include <array>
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

TEST(TsdfIntegrator, EveryVoxelKeepsTheStateItsDistanceAndWeightGive) {
  // The block keeps each voxel's state beside its distance and weight (ray
  // casting reads it alone); with a weight epsilon that leaves some observed
  // voxels unknown, and at a finer voxel, every state must still be the
  // classifier's.
  for (const double voxel : {0.10, 0.05}) {
    MapConfig config;
    config.voxel_size_m = voxel;
    config.unknown_weight_epsilon = 0.05;
    const auto layer = integrated_room(config, 3);
    std::array<int, 3> per_state{};
    for (const auto& index : layer.block_indices()) {
      const TsdfBlock& block = *layer.block(index);
      for (int i = 0; i < kBlockVoxels; ++i) {
        const VoxelState state = block.state(i);
        ASSERT_EQ(state, layer.classifier()(block.distance(i), block.weight(i)))
            << "voxel " << i << " of block " << index.transpose();
        ++per_state[static_cast<int>(state)];
      }
    }
    for (const int count : per_state) EXPECT_GT(count, 1000) << "voxel " << voxel;
  }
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
  // More than a voxel behind the surface, less sure it is there: the
  // weight falls linearly to zero at the truncation, (0.3 - 0.15) / (0.3 -
  // 0.1) of it at 0.15 m behind.
  const auto behind = layer.at({2.15, 0.02, 0.02});
  EXPECT_NEAR(behind.distance_m, -0.15, 1e-3);
  EXPECT_NEAR(behind.weight, 0.25 * 0.15 / 0.2, 1e-3);
  // Beyond the truncation, untouched.
  EXPECT_EQ(layer.at({2.35, 0.02, 0.02}).state, VoxelState::kUnknown);
  EXPECT_EQ(layer.at({2.35, 0.02, 0.02}).weight, 0.0f);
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
  // Carved up to one truncation short of the range, where a surface just
  // beyond the range could no longer reach.
  const double carved_to = camera.max_range_m - layer.truncation_m();
  ASSERT_NEAR(carved_to, 4.7, 1e-6) << "the voxel centres below sit either side of it";
  EXPECT_EQ(layer.at({4.65, 0.05, 0.05}).state, VoxelState::kFree);
  EXPECT_EQ(layer.at({4.75, 0.05, 0.05}).state, VoxelState::kUnknown)
      << "carved within a truncation of the range";
  EXPECT_EQ(layer.at({5.5, 0.0, 0.0}).state, VoxelState::kUnknown) << "carved beyond max range";

  TsdfLayer beyond(MapConfig{});
  frame.depth_m.assign(frame.depth_m.size(), 7.0f);  // beyond range: the same as a miss
  integrator.integrate(frame, beyond);
  EXPECT_EQ(beyond.at({4.5, 0.0, 0.0}).state, VoxelState::kFree);
  EXPECT_EQ(beyond.at({5.5, 0.0, 0.0}).state, VoxelState::kUnknown);
}

TEST(TsdfIntegrator, SurfacesFacingTheImageEdgesGiveEveryUpdatedVoxelAWeight) {
  // A sphere around the camera faces every pixel's ray, whose length exceeds
  // its depth towards the image's edges: behind the surface there the
  // distance along the normal outgrows the depth difference, and with it the
  // truncation band.
  const auto camera = test_camera();
  DepthFrame frame;
  frame.camera = camera;
  frame.world_from_camera = look_at({0, 0, 0}, {1, 0, 0});
  constexpr double kRadius = 2.0;
  for (int v = 0; v < camera.height; ++v) {
    for (int u = 0; u < camera.width; ++u) {
      const Eigen::Vector3d ray((u + 0.5 - camera.cx) / camera.fx,
                                (v + 0.5 - camera.cy) / camera.fy, 1.0);
      frame.depth_m.push_back(static_cast<float>(kRadius / ray.norm()));
    }
  }
  TsdfLayer layer(MapConfig{.free_space_carving = false});
  const auto result = TsdfIntegrator().integrate(frame, layer);
  // A first frame's updates are its voxels of positive weight: none has a
  // weight of zero (a distance of 0/0) or below.
  std::size_t weighted = 0;
  for (const auto& index : layer.block_indices()) {
    const TsdfBlock& block = *layer.block(index);
    for (int i = 0; i < kBlockVoxels; ++i) {
      ASSERT_GE(block.weight(i), 0.0f) << "voxel " << i << " of block " << index.transpose();
      weighted += block.weight(i) > 0.0f;
    }
  }
  EXPECT_GT(weighted, 1000u);
  EXPECT_EQ(weighted, result.voxels_updated);
}

TEST(TsdfIntegrator, ACameraWithoutMinimumRangeKeepsWeightsFinite) {
  auto camera = test_camera();
  camera.min_range_m = 0.0;
  DepthFrame frame;
  frame.camera = camera;
  frame.world_from_camera = look_at({0, 0, 0}, {1, 0, 0});
  frame.depth_m.assign(static_cast<std::size_t>(camera.width) * camera.height, 1e-30f);
  TsdfLayer layer(MapConfig{});
  TsdfIntegrator().integrate(frame, layer);
  frame.depth_m.assign(frame.depth_m.size(), 1.0f);
  TsdfIntegrator().integrate(frame, layer);
  for (const auto& index : layer.block_indices()) {
    const TsdfBlock& block = *layer.block(index);
    for (int i = 0; i < kBlockVoxels; ++i) {
      ASSERT_TRUE(std::isfinite(block.distance(i)) && std::isfinite(block.weight(i)))
          << "voxel " << i << " of block " << index.transpose();
    }
  }
  EXPECT_EQ(layer.at({1.05, 0.0, 0.0}).state, VoxelState::kOccupied);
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

struct PostViews {
  int column_free = 0;      // voxels of the post's column seen free
  int column_occupied = 0;  // and occupied
  int bare_heights = 0;     // column heights without an occupied voxel near the post
  int free_voxels = 0;      // in the whole map
};

// A 2 cm post in one corner of a column of 10 cm voxels, above a floor, seen
// from sixteen sides 3 m away and from above, three frames from each: most
// rays through the voxels' centres pass the post and reach the floor, and
// carve its voxels unless something keeps them. The sent poses may carry a
// yaw error drifting from -limit to +limit over the 48 frames (as a state
// estimate drifts), which moves the post in the map by up to 3 m x the
// limit: then an occupied voxel that near counts. The column's
// lowest voxel lies within the floor's truncation band, where the floor's
// distance rules either way, and is left out.
PostViews post_after_views(const MapConfig& config, double yaw_limit_rad) {
  testing::AnalyticScene scene;
  scene.add(testing::make_floor(0.0));
  scene.add(testing::make_box({2.0, 0.0, 0.0}, {2.02, 0.02, 1.6}));
  TsdfLayer layer(config);
  TsdfIntegrator integrator;
  const Eigen::Vector3d post(2.01, 0.01, 0.8);
  int sent_frames = 0;
  for (int i = 0; i < 16; ++i) {
    const double angle = i * std::numbers::pi / 8.0;
    const Eigen::Vector3d position =
        post + Eigen::Vector3d(3.0 * std::cos(angle), 3.0 * std::sin(angle), 1.4);
    for (int repeat = 0; repeat < 3; ++repeat) {
      const double yaw_offset = yaw_limit_rad * (2.0 * sent_frames++ / 47.0 - 1.0);
      const Eigen::Isometry3d truth = look_at(position, post);
      Eigen::Isometry3d sent = truth;
      sent.linear() = Eigen::AngleAxisd(yaw_offset, Eigen::Vector3d::UnitZ()) * truth.linear();
      DepthFrame frame = scene.render(test_camera(640, 480), truth);
      frame.world_from_camera = sent;
      integrator.integrate(frame, layer);
    }
  }
  PostViews views;
  const double near_m = 3.0 * yaw_limit_rad + config.voxel_size_m;
  const int reach = static_cast<int>(std::ceil(near_m / config.voxel_size_m)) + 1;
  for (int k = 2; k < 16; ++k) {
    const VoxelState state = layer.obstacle_state(VoxelIndex(20, 0, k));
    views.column_free += state == VoxelState::kFree;
    views.column_occupied += state == VoxelState::kOccupied;
    bool held = false;
    for (int y = -reach; y <= reach; ++y) {
      for (int x = 20 - reach; x <= 20 + reach; ++x) {
        const VoxelIndex voxel(x, y, k);
        const Eigen::Vector3d offset = layer.grid().centre_of(voxel) - post;
        held = held || (offset.head<2>().norm() <= near_m &&
                        layer.obstacle_state(voxel) == VoxelState::kOccupied);
      }
    }
    views.bare_heights += !held;
  }
  for (const auto& index : layer.block_indices()) {
    const VoxelIndex first = VoxelGrid::first_voxel_of(index);
    for (int i = 0; i < kBlockVoxels; ++i) {
      views.free_voxels +=
          layer.obstacle_state(first + VoxelGrid::local_of(i)) == VoxelState::kFree;
    }
  }
  return views;
}

MapConfig with_surface_evidence(int frames) {
  MapConfig config;
  config.surface_evidence_frames = frames;
  return config;
}

TEST(TsdfIntegrator, SurfaceEvidenceKeepsStructuresThinnerThanAVoxel) {
  const PostViews bare = post_after_views(with_surface_evidence(0), 0.0);
  const PostViews held = post_after_views(with_surface_evidence(2), 0.0);
  EXPECT_GT(bare.column_free, 10) << "rays passing the post carve it";
  EXPECT_EQ(held.column_free, 0) << "no voxel holding the post may become traversable";
  EXPECT_GT(held.column_occupied, 10);
  EXPECT_GT(held.free_voxels, 0.95 * bare.free_voxels) << "free space elsewhere stays free";
}

TEST(TsdfIntegrator, SurfaceEvidenceKeepsThinStructuresUnderPoseDrift) {
  const double yaw_limit = 5.0 * std::numbers::pi / 180.0;
  const PostViews bare = post_after_views(with_surface_evidence(0), yaw_limit);
  const PostViews held = post_after_views(with_surface_evidence(2), yaw_limit);
  EXPECT_GT(bare.bare_heights, 10) << "the drifting post is carved wherever it was";
  EXPECT_EQ(held.bare_heights, 0) << "every height keeps an obstacle near the post";
  EXPECT_GT(held.free_voxels, 0.95 * bare.free_voxels);
}

TEST(TsdfIntegrator, SurfaceEvidenceLetsGoOfWhatHasGone) {
  // A post seen for a while, then gone (moved, or a person who walked on):
  // frames that see through its place release it.
  testing::AnalyticScene with_post;
  with_post.add(testing::make_box({2.0, -6, -6}, {2.5, 6, 6}));
  with_post.add(testing::make_box({1.0, -0.05, -0.05}, {1.02, 0.05, 0.05}));
  testing::AnalyticScene without_post;
  without_post.add(testing::make_box({2.0, -6, -6}, {2.5, 6, 6}));
  TsdfLayer layer(with_surface_evidence(2));
  TsdfIntegrator integrator;
  const Eigen::Isometry3d pose = look_at({-1.0, 0.3, 0.0}, {2.0, 0.0, 0.0});
  for (int i = 0; i < 5; ++i) integrator.integrate(with_post.render(test_camera(), pose), layer);
  const VoxelIndex post = layer.grid().voxel_of({1.01, 0.0, 0.0});
  ASSERT_EQ(layer.obstacle_state(post), VoxelState::kOccupied);
  for (int i = 0; i < 2; ++i) integrator.integrate(without_post.render(test_camera(), pose), layer);
  EXPECT_NE(layer.obstacle_state(post), VoxelState::kOccupied);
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

// At the weight cap a frame moves a voxel's average by a thousandth of its
// difference to the measurement: for a surface 3 cm from the voxel's
// centre, less than half a quantisation step, which rounding alone dropped
// every frame.
TEST(TsdfIntegrator, AVoxelAtTheWeightCapStillFollowsAMovedSurface) {
  testing::AnalyticScene scene;
  scene.add(testing::make_box({0.98, -5, -5}, {1.5, 5, 5}));
  MapConfig config;
  TsdfLayer layer(config);
  const VoxelIndex voxel = layer.grid().voxel_of({0.95, 0.0, 0.0});
  const BlockIndex block = VoxelGrid::block_of(voxel);
  layer.insert(block, std::make_unique<TsdfBlock>(layer.truncation_m(), layer.classifier()));
  // Where the surface was seen for a long time: on the voxel's centre.
  layer.block(block)->set(VoxelGrid::linear_in_block(voxel), 0.0f,
                          static_cast<float>(config.max_weight));
  const auto frame = scene.render(test_camera(), look_at({0, 0, 0}, {1, 0, 0}));
  TsdfIntegrator integrator;
  for (int i = 0; i < 200; ++i) integrator.integrate(frame, layer);
  const VoxelSample moved = layer.voxel(voxel);
  EXPECT_EQ(moved.weight, static_cast<float>(config.max_weight));
  // About 0.65 mm as an exact average; a step a frame at most (1.8 mm).
  EXPECT_GT(moved.distance_m, 0.0003f);
  EXPECT_LT(moved.distance_m, 0.002f);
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
