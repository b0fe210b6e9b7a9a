#include "planning/visibility.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numbers>
#include <random>
#include <set>

#include "map/tsdf_integrator.h"
#include "planning/gains/reconstruction_gain.h"
#include "planning/gains/surface_frontier_gain.h"
#include "planning/gains/unknown_volume_gain.h"
#include "planning/gains/voxel_confidence_gain.h"
#include "planning/motion_model.h"
#include "planning/viewpoint_evaluator.h"
#include "support/analytic_scene.h"

namespace ipp::planning {
namespace {

std::set<std::tuple<int, int, int>> as_set(std::span<const VisibleVoxel> visible,
                                           std::size_t* total = nullptr) {
  std::set<std::tuple<int, int, int>> out;
  for (const auto& v : visible) out.emplace(v.index.x(), v.index.y(), v.index.z());
  if (total) *total = visible.size();
  return out;
}

std::vector<VisibleVoxel> cast(const VisibilityCaster& caster, const Eigen::Vector3d& viewpoint,
                               CastMode mode, std::size_t* steps = nullptr) {
  VisibilityCaster::Buffers buffers;
  const auto visible = caster.cast(viewpoint, mode, buffers, steps);
  return {visible.begin(), visible.end()};
}

map::TsdfLayer room_map(int views) {
  map::TsdfLayer layer(map::MapConfig{});
  const auto scene = testing::room_scene();
  for (const auto& pose : testing::room_viewpoints(views)) {
    map::TsdfIntegrator().integrate(scene.render(testing::test_camera(), pose), layer);
  }
  return layer;
}

TEST(Visibility, IterativeCastingFindsWhatDenseCastingFinds) {
  const auto layer = room_map(12);
  // 1: every voxel at full range gets a ray (the paper's comparison); 3:
  // the presets' sub-sampling, where near space is still seen whole.
  for (const double subsampling : {1.0, 3.0}) {
    ViewConfig view;
    view.subsampling = subsampling;
    const VisibilityCaster caster(layer, view);
    for (const Eigen::Vector3d& viewpoint :
         {Eigen::Vector3d(0, 0, 1.5), Eigen::Vector3d(-3, 2, 1.0), Eigen::Vector3d(3, -3, 2.0)}) {
      std::size_t dense_steps = 0;
      std::size_t iterative_steps = 0;
      const auto dense = as_set(cast(caster, viewpoint, CastMode::kDense, &dense_steps));
      const auto iterative =
          as_set(cast(caster, viewpoint, CastMode::kIterative, &iterative_steps));
      std::size_t found = 0;
      for (const auto& voxel : dense) found += iterative.contains(voxel);
      EXPECT_GE(static_cast<double>(found) / dense.size(), 0.99)
          << "f_sub " << subsampling << " at " << viewpoint.transpose();
      EXPECT_LT(iterative_steps, dense_steps) << "iterative casting visits fewer voxels";
      if (subsampling == 1.0) {
        EXPECT_LT(iterative_steps * 3, dense_steps * 2) << "far fewer with a ray per voxel";
      }
    }
  }
}

TEST(Visibility, IterativeCastingSeesWallsMetAtAGlancingAngle) {
  // A corridor 2 m wide, mapped from its middle looking both ways along it:
  // from inside, its walls are met at ever more glancing angles, where rays
  // that end a voxel apart in depth may leave surface between them unseen.
  testing::AnalyticScene scene;
  scene.add(testing::make_floor(0.0));
  scene.add(testing::make_box({-10, -1.2, 0}, {10, -1.0, 3}));
  scene.add(testing::make_box({-10, 1.0, 0}, {10, 1.2, 3}));
  map::TsdfLayer layer(map::MapConfig{});
  for (const double x : {-4.0, 0.0, 4.0}) {
    for (const double towards : {-1.0, 1.0}) {
      const Eigen::Vector3d from(x, 0.0, 1.5);
      map::TsdfIntegrator().integrate(
          scene.render(testing::test_camera(320, 240),
                       testing::look_at(from, from + Eigen::Vector3d(towards, 0, 0))),
          layer);
    }
  }
  ViewConfig view;
  view.subsampling = 1.0;
  const VisibilityCaster caster(layer, view);
  std::size_t dense_found = 0;
  std::size_t both_found = 0;
  for (const Eigen::Vector3d& viewpoint :
       {Eigen::Vector3d(-2.0, 0.3, 1.2), Eigen::Vector3d(1.0, -0.4, 1.8),
        Eigen::Vector3d(3.0, 0.6, 0.9)}) {
    const auto dense = as_set(cast(caster, viewpoint, CastMode::kDense));
    const auto iterative = as_set(cast(caster, viewpoint, CastMode::kIterative));
    dense_found += dense.size();
    for (const auto& voxel : dense) both_found += iterative.contains(voxel);
  }
  EXPECT_GT(dense_found, 3000u) << "the walls and floor were seen";
  EXPECT_GE(static_cast<double>(both_found) / dense_found, 0.99);
}

TEST(Visibility, IterativeCastingSeesSmallObjectsInOpenSpace) {
  // Cubes half a voxel to two voxels wide scattered through mapped open
  // space: a ray that started later than where its gap is a voxel wide
  // could pass one between the rays around it and miss its surface, or look
  // through it. (Starting rays up to one and a half times as far out where
  // the rays around them had seen only free space left a 0.1 m cube unseen
  // and reported voxels behind others.)
  struct Cube {
    Eigen::Vector3d centre;
    double side;
  };
  std::vector<Cube> cubes;
  testing::AnalyticScene scene;
  scene.add(testing::make_floor(0.0));
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> across(-6.0, 6.0);
  std::uniform_real_distribution<double> height(0.4, 2.6);
  std::uniform_real_distribution<double> side(0.05, 0.2);
  while (cubes.size() < 120) {
    const double x = across(rng);
    const double y = across(rng);
    const double z = height(rng);
    const Cube cube{{x, y, z}, side(rng)};
    if (cube.centre.head<2>().norm() < 1.0) continue;
    const Eigen::Vector3d half = Eigen::Vector3d::Constant(cube.side / 2.0);
    scene.add(testing::make_box(cube.centre - half, cube.centre + half));
    cubes.push_back(cube);
  }
  map::TsdfLayer layer(map::MapConfig{});
  for (const double x : {-3.0, 0.0, 3.0}) {
    for (const double y : {-3.0, 0.0, 3.0}) {
      for (int quarter = 0; quarter < 4; ++quarter) {
        const double yaw = quarter * std::numbers::pi / 2.0;
        const Eigen::Vector3d from(x, y, 1.5);
        const Eigen::Vector3d forward(std::cos(yaw), std::sin(yaw), 0.0);
        map::TsdfIntegrator().integrate(
            scene.render(testing::test_camera(320, 240), testing::look_at(from, from + forward)),
            layer);
      }
    }
  }
  // The cube an occupied voxel's centre lies within a voxel of (-1 for the
  // floor's).
  const double voxel = layer.grid().voxel_size();
  const auto cube_of = [&](const VisibleVoxel& v) {
    const Eigen::Vector3d at = layer.grid().centre_of(v.index);
    for (std::size_t i = 0; i < cubes.size(); ++i) {
      if ((at - cubes[i].centre).cwiseAbs().maxCoeff() <= cubes[i].side / 2.0 + voxel) {
        return static_cast<int>(i);
      }
    }
    return -1;
  };
  struct Seen {
    std::set<std::tuple<int, int, int>> voxels;  // on cubes
    std::set<int> cubes;
  };
  const auto seen_on_cubes = [&](std::span<const VisibleVoxel> visible) {
    Seen seen;
    for (const auto& v : visible) {
      if (v.sample.state != map::VoxelState::kOccupied) continue;
      const int cube = cube_of(v);
      if (cube < 0) continue;
      seen.voxels.emplace(v.index.x(), v.index.y(), v.index.z());
      seen.cubes.insert(cube);
    }
    return seen;
  };
  for (const double subsampling : {1.0, 3.0}) {
    ViewConfig view;
    view.subsampling = subsampling;
    const VisibilityCaster caster(layer, view);
    std::size_t dense_cube_voxels = 0;
    std::size_t cube_voxels_found = 0;
    std::size_t narrow_cubes_seen = 0;
    for (const Eigen::Vector3d& viewpoint :
         {Eigen::Vector3d(0.2, 0.1, 1.5), Eigen::Vector3d(-1.5, 2.0, 1.0),
          Eigen::Vector3d(2.0, -1.5, 2.0), Eigen::Vector3d(1.5, 1.5, 1.2)}) {
      const auto dense = cast(caster, viewpoint, CastMode::kDense);
      const auto iterative = cast(caster, viewpoint, CastMode::kIterative);
      const Seen densely = seen_on_cubes(dense);
      const Seen iteratively = seen_on_cubes(iterative);
      dense_cube_voxels += densely.voxels.size();
      for (const auto& v : densely.voxels) cube_voxels_found += iteratively.voxels.contains(v);
      for (const int cube : densely.cubes) {
        EXPECT_TRUE(iteratively.cubes.contains(cube))
            << "f_sub " << subsampling << " at " << viewpoint.transpose() << ": the "
            << cubes[cube].side << " m cube at " << cubes[cube].centre.transpose() << " unseen";
        narrow_cubes_seen += cubes[cube].side < voxel;
      }
      // Through a cube into unknown space or onto another surface.
      const auto everything_dense = as_set(dense);
      for (const auto& v : as_set(iterative)) {
        EXPECT_TRUE(everything_dense.contains(v))
            << "f_sub " << subsampling << ": iterative casting looked through a surface at "
            << std::get<0>(v) << " " << std::get<1>(v) << " " << std::get<2>(v);
      }
    }
    EXPECT_GT(narrow_cubes_seen, 10u) << "cubes narrower than a voxel are in the map";
    EXPECT_GE(static_cast<double>(cube_voxels_found) / dense_cube_voxels, 0.995)
        << "f_sub " << subsampling;
  }
}

TEST(Visibility, EachVoxelOnceAndRaysStopAtSurfaces) {
  const auto layer = room_map(12);
  const VisibilityCaster caster(layer, ViewConfig{});
  std::size_t total = 0;
  const auto unique = as_set(cast(caster, {0, 0, 1.5}, CastMode::kIterative), &total);
  EXPECT_EQ(unique.size(), total) << "no voxel counted twice";

  // A wall observed head-on: no ray gets past its first occupied voxel
  // (unknown space, by contrast, is looked through).
  map::TsdfLayer wall(map::MapConfig{});
  testing::AnalyticScene scene;
  scene.add(testing::make_box({2.0, -6, -6}, {3.0, 6, 6}));
  map::TsdfIntegrator().integrate(
      scene.render(testing::test_camera(), testing::look_at({0, 0, 0}, {1, 0, 0})), wall);
  ViewConfig view;
  view.target_min = {-10, -1, -1};
  view.target_max = {10, 1, 1};
  view.subsampling = 1.0;  // a ray per voxel at full range: every voxel of the face
  const VisibilityCaster caster_of_wall(wall, view);
  for (const CastMode mode : {CastMode::kDense, CastMode::kIterative}) {
    const auto found = as_set(cast(caster_of_wall, {0, 0, 0}, mode));
    std::size_t face = 0;
    for (const auto& [x, y, z] : found) {
      const Eigen::Vector3d centre = wall.grid().centre_of({x, y, z});
      EXPECT_LT(centre.x(), 2.0) << x << " " << y << " " << z;
      face += centre.x() > 1.9 && wall.voxel({x, y, z}).state == map::VoxelState::kOccupied;
    }
    // And they do reach it: the target's 20 x 20 voxels of its face
    // (occupied within a voxel of the surface) are found. A thin layer
    // square to the rays is iterative casting's worst case: before a ray
    // starts, the gap it fills leaves room for a voxel between the rays
    // around it (373 of the 400 found; in the benchmark's room 99.65 % of
    // the occupied voxels dense casting finds, in its corridors 98.64 %).
    EXPECT_GE(face, mode == CastMode::kDense ? 400u : 360u)
        << (mode == CastMode::kDense ? "dense: " : "iterative: ") << found.size()
        << " voxels found";
  }
}

TEST(Visibility, EachVoxelCarriesTheYawSectionOfItsAzimuth) {
  const auto layer = room_map(12);
  // Both modes and densities: far voxels take their ray's section, near
  // ones that of their own centre.
  for (const double subsampling : {1.0, 3.0}) {
    ViewConfig view;
    view.subsampling = subsampling;
    const VisibilityCaster caster(layer, view);
    for (const CastMode mode : {CastMode::kDense, CastMode::kIterative}) {
      const Eigen::Vector3d viewpoint(0.3, -0.2, 1.5);
      const auto visible = cast(caster, viewpoint, mode);
      ASSERT_FALSE(visible.empty());
      std::vector<int> per_section(view.yaw_sections, 0);
      for (const auto& v : visible) {
        const Eigen::Vector3d offset = layer.grid().centre_of(v.index) - viewpoint;
        double azimuth = std::atan2(offset.y(), offset.x());
        if (azimuth < 0) azimuth += 2.0 * 3.14159265358979;
        const double width = 2.0 * 3.14159265358979 / view.yaw_sections;
        // Within 1e-4 rad of a border either side is right.
        const int low = static_cast<int>((azimuth - 1e-4) / width);
        const int high = static_cast<int>((azimuth + 1e-4) / width) % view.yaw_sections;
        ASSERT_TRUE(v.section == low || v.section == high)
            << v.section << " at " << azimuth << ", f_sub " << subsampling;
        ++per_section[v.section];
      }
      for (int s = 0; s < view.yaw_sections; ++s) EXPECT_GT(per_section[s], 0) << "section " << s;
    }
  }
}

TEST(Visibility, EachVoxelCarriesItsOwnMapSampleAndNoneIsFree) {
  // Viewpoints either side of block borders and of the origin: rays follow
  // their voxel from block to block in both directions along each axis.
  const auto layer = room_map(12);
  const VisibilityCaster caster(layer, ViewConfig{});
  std::size_t unknown_in_mapped_blocks = 0;
  std::size_t surfaces = 0;
  for (const Eigen::Vector3d& viewpoint :
       {Eigen::Vector3d(0.05, -0.05, 1.55), Eigen::Vector3d(-1.65, 1.55, 0.5),
        Eigen::Vector3d(3.1, -3.3, 2.4)}) {
    for (const CastMode mode : {CastMode::kDense, CastMode::kIterative}) {
      for (const auto& v : cast(caster, viewpoint, mode)) {
        const map::VoxelSample expected = layer.voxel(v.index);
        ASSERT_EQ(v.sample.state, expected.state) << v.index.transpose();
        ASSERT_NE(expected.state, map::VoxelState::kFree) << v.index.transpose();
        // Distance and weight of surfaces only.
        const bool surface = expected.state == map::VoxelState::kOccupied;
        ASSERT_EQ(v.sample.distance_m, surface ? expected.distance_m : 0.0f) << v.index.transpose();
        ASSERT_EQ(v.sample.weight, surface ? expected.weight : 0.0f) << v.index.transpose();
        unknown_in_mapped_blocks += expected.state == map::VoxelState::kUnknown &&
                                    layer.block(map::VoxelGrid::block_of(v.index)) != nullptr;
        surfaces += surface;
      }
    }
  }
  EXPECT_GT(unknown_in_mapped_blocks, 1000u) << "the rays read unknown voxels of mapped blocks";
  EXPECT_GT(surfaces, 1000u) << "the rays met the walls";
}

TEST(Visibility, FreeAndUnknownVoxelsOfMappedBlocksReadAsTheyAre) {
  // Rays pass free and unknown voxels alike, so that over a map of nothing
  // else they take the paths they take through an empty map: the voxels a
  // cast reports are then exactly the unknown ones among those it reports
  // in the empty map. A voxel misread as free goes missing; one misread as
  // unknown is reported.
  const map::TsdfLayer empty(map::MapConfig{});
  map::TsdfLayer mapped(map::MapConfig{});
  // Free in an irregular pattern, so that both states take every place of
  // the two-bit fields in a byte.
  const auto is_free = [](const map::VoxelIndex& v) {
    return ((v.x() * 7 + v.y() * 3 + v.z() * 5) % 11 + 11) % 11 < 6;
  };
  ViewConfig view;
  view.range_m = 3.0;
  const int reach = 4;  // blocks: beyond the range from either viewpoint
  for (int bx = -reach; bx < reach; ++bx) {
    for (int by = -reach; by < reach; ++by) {
      for (int bz = -reach; bz < reach; ++bz) {
        const map::BlockIndex index(bx, by, bz);
        auto block = std::make_unique<map::TsdfBlock>(mapped.truncation_m(), mapped.classifier());
        const map::VoxelIndex first = map::VoxelGrid::first_voxel_of(index);
        for (int z = 0; z < map::kBlockSide; ++z) {
          for (int y = 0; y < map::kBlockSide; ++y) {
            for (int x = 0; x < map::kBlockSide; ++x) {
              const map::VoxelIndex voxel = first + map::VoxelIndex(x, y, z);
              if (is_free(voxel)) {
                block->set(map::VoxelGrid::linear_in_block(voxel), mapped.truncation_m(), 1.0f);
              }
            }
          }
        }
        mapped.insert(index, std::move(block));
      }
    }
  }
  for (int x = 0; x < 11; ++x) {
    const map::VoxelIndex voxel(x, -2, 1);
    ASSERT_EQ(mapped.state(voxel),
              is_free(voxel) ? map::VoxelState::kFree : map::VoxelState::kUnknown);
  }
  for (const double subsampling : {1.0, 3.0}) {
    view.subsampling = subsampling;
    for (const Eigen::Vector3d& viewpoint :
         {Eigen::Vector3d(0.05, -0.05, 0.3), Eigen::Vector3d(-1.65, 1.55, -0.4)}) {
      for (const CastMode mode : {CastMode::kDense, CastMode::kIterative}) {
        std::set<std::tuple<int, int, int>> expected;
        for (const auto& v : cast(VisibilityCaster(empty, view), viewpoint, mode)) {
          if (!is_free(v.index)) expected.emplace(v.index.x(), v.index.y(), v.index.z());
        }
        std::size_t reported = 0;
        const auto found = as_set(cast(VisibilityCaster(mapped, view), viewpoint, mode), &reported);
        EXPECT_GT(expected.size(), 10000u);
        EXPECT_EQ(reported, found.size()) << "each voxel once";
        EXPECT_TRUE(found == expected)
            << "f_sub " << subsampling << ", " << (mode == CastMode::kDense ? "dense" : "iterative")
            << ": " << found.size() << " voxels reported, " << expected.size() << " unknown ones";
      }
    }
  }
}

TEST(Visibility, OnlyTheTargetRegionCounts) {
  const map::TsdfLayer empty(map::MapConfig{});
  ViewConfig view;
  view.target_min = {0, -10, -10};
  view.target_max = {10, 10, 10};
  const auto visible = cast(VisibilityCaster(empty, view), {-0.05, 0, 0}, CastMode::kIterative);
  EXPECT_FALSE(visible.empty());
  for (const auto& v : visible) EXPECT_GE(v.index.x(), 0);
}

TEST(Visibility, ATargetKeepsExactlyTheVoxelsOfAnUnboundedCastWithinIt) {
  // Rays enter and leave a box, from inside it, from beside and from above
  // it, across block borders both ways: what dense casting finds is what it
  // finds without a target, less what lies outside. In an unmapped world
  // every ray crosses the box's faces it points at; in the room, the walls
  // stop rays (the box itself is mostly free there, and free voxels are not
  // reported).
  const map::TsdfLayer unmapped(map::MapConfig{});
  const auto room = room_map(2);
  ViewConfig boxed;
  boxed.target_min = {-1.75, -2.35, 0.45};
  boxed.target_max = {2.25, 1.65, 2.05};
  for (const auto& [layer, least] : {std::pair<const map::TsdfLayer*, std::size_t>(&unmapped, 5000),
                                     std::pair<const map::TsdfLayer*, std::size_t>(&room, 400)}) {
    const VisibilityCaster everywhere(*layer, ViewConfig{});
    const VisibilityCaster within(*layer, boxed);
    const auto inside = [&](const map::VoxelIndex& v) {
      const Eigen::Vector3d centre = layer->grid().centre_of(v);
      return (centre.array() >= boxed.target_min.array()).all() &&
             (centre.array() <= boxed.target_max.array()).all();
    };
    std::size_t least_found = std::numeric_limits<std::size_t>::max();
    for (const Eigen::Vector3d& viewpoint :
         {Eigen::Vector3d(0.05, -0.05, 1.55), Eigen::Vector3d(-3.2, 0.4, 1.2),
          Eigen::Vector3d(3.3, 2.6, 0.3), Eigen::Vector3d(0.6, -0.3, 2.6)}) {
      std::set<std::tuple<int, int, int>> expected;
      for (const auto& v : cast(everywhere, viewpoint, CastMode::kDense)) {
        if (inside(v.index)) expected.emplace(v.index.x(), v.index.y(), v.index.z());
      }
      std::size_t total = 0;
      const auto found = as_set(cast(within, viewpoint, CastMode::kDense), &total);
      EXPECT_EQ(found.size(), total) << "no voxel twice";
      EXPECT_TRUE(found == expected)
          << viewpoint.transpose() << ": " << found.size() << " against " << expected.size();
      least_found = std::min(least_found, expected.size());
    }
    EXPECT_GT(least_found, least) << (layer == &room ? "room" : "unmapped");
  }
}

TEST(Gains, UnknownVolumeCountsHandCountedVoxels) {
  // All unknown: a viewpoint sees the full cylinder-like volume; with the
  // target cut down to a 1 m box in front, only its voxels count.
  const map::TsdfLayer empty(map::MapConfig{});
  ViewConfig view;
  view.subsampling = 1.0;
  view.target_min = {1.0, -0.5, -0.5};
  view.target_max = {2.0, 0.5, 0.5};
  const UnknownVolumeGain gain;
  const double fov = 90.0 * 3.14159265 / 180.0;
  ViewpointEvaluator dense(empty, gain, view, fov, CastMode::kDense);
  ViewpointEvaluator iterative(empty, gain, view, fov, CastMode::kIterative);
  const auto all = dense.evaluate({0.05, 0.05, 0.05}, 0.0);
  const auto most = iterative.evaluate({0.05, 0.05, 0.05}, 0.0);
  // Voxel centres with x in [1.05, 1.95] and y, z in [-0.45, 0.45]: 10^3.
  EXPECT_DOUBLE_EQ(all.gain, 1000.0);
  EXPECT_GE(most.gain, 990.0);
  EXPECT_LE(most.gain, 1000.0) << "no voxel counted twice";
  EXPECT_LT(std::abs(all.yaw), 0.8) << "faces the target at +x";
  EXPECT_LT(std::abs(most.yaw), 0.8);
}

// Sets a voxel as if integrated: the state follows from the distance and
// weight (VoxelClassifier).
void set_voxel(map::TsdfLayer& layer, const map::VoxelIndex& voxel, float distance_m,
               float weight) {
  const map::BlockIndex block = map::VoxelGrid::block_of(voxel);
  if (layer.block(block) == nullptr) {
    layer.insert(block, std::make_unique<map::TsdfBlock>(layer.truncation_m(), layer.classifier()));
  }
  layer.block(block)->set(map::VoxelGrid::linear_in_block(voxel), distance_m, weight);
}

TEST(Gains, EachGainCountsTheHandCountedVoxelsOfASyntheticWall) {
  // A wall 10 x 10 voxels wide and two deep, 2 m ahead. Its face (x index
  // 20): the lower half by y seen little (weight 0.2), the upper half well
  // (0.8). Its back (x index 21), seen little, borders unknown space behind
  // and would count in every gain if the viewpoint saw through the face.
  // Free space lines its rim, so that only its front can border unknown
  // space; in front (x index 19) the half below z = 0 is free, the half
  // above unknown. The target is the three layers.
  map::TsdfLayer layer(map::MapConfig{});
  constexpr float kFree = 0.5f;
  int low_weight = 0;
  for (int y = -6; y <= 5; ++y) {
    for (int z = -6; z <= 5; ++z) {
      const bool wall = y >= -5 && y <= 4 && z >= -5 && z <= 4;
      if (!wall) {
        set_voxel(layer, {20, y, z}, kFree, 1.0f);
        set_voxel(layer, {21, y, z}, kFree, 1.0f);
        continue;
      }
      set_voxel(layer, {21, y, z}, 0.0f, 0.2f);
      set_voxel(layer, {20, y, z}, 0.0f, y < 0 ? 0.2f : 0.8f);
      low_weight += y < 0;
      if (z < 0) set_voxel(layer, {19, y, z}, kFree, 1.0f);
    }
  }
  ASSERT_EQ(low_weight, 50);
  ViewConfig view;
  view.subsampling = 1.0;
  view.target_min = {1.9, -0.5, -0.5};
  view.target_max = {2.2, 0.5, 0.5};
  const Eigen::Vector3d viewpoint(0.05, 0.05, 0.05);
  // By hand: 50 unknown voxels in front (z >= 0), each beside the wall; 100
  // face voxels, 50 of them below the confidence threshold and the 50 with
  // z >= 0 bordering the unknown ones; none of the back.
  double reconstruction_expected = 50.0;
  const ReconstructionGain reconstruction(0.01);
  for (int y = -5; y <= 4; ++y) {
    for (int z = -5; z <= 4; ++z) {
      const map::VoxelIndex wall(20, y, z);
      reconstruction_expected += reconstruction.voxel_gain(
          layer, wall, layer.voxel(wall), (layer.grid().centre_of(wall) - viewpoint).squaredNorm());
    }
  }
  const UnknownVolumeGain unknown;
  const SurfaceFrontierGain frontiers;
  const VoxelConfidenceGain confidence(0.4);
  const std::vector<std::pair<const Gain*, double>> expected = {
      {&unknown, 50.0},
      {&frontiers, 50.0},
      {&confidence, 100.0},
      {&reconstruction, reconstruction_expected}};
  const double fov = 90.0 * std::numbers::pi / 180.0;
  for (const auto& [gain, count] : expected) {
    ViewpointEvaluator dense(layer, *gain, view, fov, CastMode::kDense);
    ViewpointEvaluator iterative(layer, *gain, view, fov, CastMode::kIterative);
    const auto all = dense.evaluate(viewpoint, 0.0);
    const auto most = iterative.evaluate(viewpoint, 0.0);
    EXPECT_NEAR(all.gain, count, 1e-9);
    // A wall met head-on is where iterative casting loses most: the rays
    // around a ray that has yet to start may all stop on the wall when it
    // would have hit a voxel between theirs (3 of the 150 here).
    EXPECT_GE(most.gain, 0.97 * count);
    EXPECT_LE(most.gain, count + 1e-9) << "no voxel counted twice";
  }
}

// A closed 8 x 8 x 4 m room, so that every ray of a camera ends on a
// surface within range.
testing::AnalyticScene closed_room() {
  testing::AnalyticScene scene;
  scene.add(testing::make_box({-4.5, -4.5, -1.0}, {4.5, 4.5, 0.0}));
  scene.add(testing::make_box({-4.5, -4.5, 4.0}, {4.5, 4.5, 5.0}));
  scene.add(testing::make_box({-4.5, -4.5, 0.0}, {-4.0, 4.5, 4.0}));
  scene.add(testing::make_box({4.0, -4.5, 0.0}, {4.5, 4.5, 4.0}));
  scene.add(testing::make_box({-4.0, -4.5, 0.0}, {4.0, -4.0, 4.0}));
  scene.add(testing::make_box({-4.0, 4.0, 0.0}, {4.0, 4.5, 4.0}));
  return scene;
}

void expect_nothing_left_where_seen(const testing::AnalyticScene& scene, map::TsdfLayer& layer,
                                    ViewpointEvaluator& evaluator, int sections) {
  // Off the voxel centres' planes, which the image's borders would cut.
  const Eigen::Vector3d at(0.02, 0.03, 2.0);
  const auto before = evaluator.gains_by_yaw(at);
  ASSERT_EQ(before.size(), static_cast<std::size_t>(sections));
  for (const std::size_t window : {std::size_t{0}, std::size_t{5}}) {
    const double yaw = before[window].yaw;
    map::TsdfIntegrator().integrate(
        scene.render(testing::test_camera(320, 240),
                     testing::look_at(at, at + Eigen::Vector3d(std::cos(yaw), std::sin(yaw), 0))),
        layer);
    const auto after = evaluator.gains_by_yaw(at);
    EXPECT_GT(before[window].gain, 10000.0);
    // Counting the band's corners outside the image left 11-13 % here.
    EXPECT_LT(after[window].gain, 0.01 * before[window].gain)
        << sections << " sections, yaw " << yaw;
  }
}

// The camera's 90 degrees in 12 sections of 30, and in 10 of 36, where a
// window reaches 18 degrees beyond either side of the image.
TEST(Gains, AViewJustTakenLeavesNothingToGainAtItsYaw) {
  const testing::AnalyticScene scene = closed_room();
  for (const int sections : {12, 10}) {
    map::TsdfLayer layer(map::MapConfig{});
    const UnknownVolumeGain gain;
    ViewConfig view;
    view.yaw_sections = sections;
    ViewpointEvaluator evaluator(layer, gain, view, 90.0 * std::numbers::pi / 180.0);
    expect_nothing_left_where_seen(scene, layer, evaluator, sections);
  }
}

TEST(Gains, WithNothingToGainTheCameraLooksTheWayItIsAsked) {
  const map::TsdfLayer empty(map::MapConfig{});
  ViewConfig view;
  view.target_min = {50, 50, 50};
  view.target_max = {51, 51, 51};
  const UnknownVolumeGain gain;
  ViewpointEvaluator evaluator(empty, gain, view, 90.0 * 3.14159265 / 180.0);
  for (const double preferred : {-2.9, -1.0, 0.3, 2.0, 3.1}) {
    const auto best = evaluator.evaluate({0, 0, 0}, preferred);
    EXPECT_EQ(best.gain, 0.0);
    // Yaws come in 30 degree steps: the nearest is at most 15 degrees off.
    EXPECT_LE(std::abs(yaw_difference(preferred, best.yaw)), 0.2618 + 1e-6) << preferred;
  }
}

TEST(Gains, BestYawFacesTheUnknownSide) {
  // Observe the half-space x < 0 from the origin; the unknown side is +x.
  map::TsdfLayer layer(map::MapConfig{});
  testing::AnalyticScene scene;
  scene.add(testing::make_box({-4.5, -10, -10}, {-4.0, 10, 10}));
  for (const double yaw : {2.4, 3.14159, -2.4}) {
    const Eigen::Vector3d forward(std::cos(yaw), std::sin(yaw), 0.0);
    map::TsdfIntegrator().integrate(
        scene.render(testing::test_camera(), testing::look_at({0, 0, 0}, forward)), layer);
  }
  const UnknownVolumeGain gain;
  ViewpointEvaluator evaluator(layer, gain, ViewConfig{}, 1.5707963);
  // Preferring the seen side: only the gain can turn the camera round.
  const auto best = evaluator.evaluate({0, 0, 0}, 3.0);
  EXPECT_LT(std::abs(best.yaw), 1.0) << "yaw " << best.yaw;
  EXPECT_GT(best.gain, 0.0);
}

TEST(Gains, VoxelKindsCountAsTheirDefinitionsSay) {
  // A wall observed once from 2 m: its surface voxels have weight 1/4.
  map::TsdfLayer layer(map::MapConfig{});
  testing::AnalyticScene scene;
  scene.add(testing::make_box({2.0, -5, -5}, {3.0, 5, 5}));
  map::TsdfIntegrator().integrate(
      scene.render(testing::test_camera(), testing::look_at({0, 0, 0}, {1, 0, 0})), layer);
  const map::VoxelIndex surface = layer.grid().voxel_of({2.05, 0.05, 0.05});
  const map::VoxelIndex front = layer.grid().voxel_of({1.95, 0.05, 0.05});
  const map::VoxelIndex unknown = layer.grid().voxel_of({2.55, 0.05, 0.05});
  ASSERT_EQ(layer.voxel(surface).state, map::VoxelState::kOccupied);
  ASSERT_EQ(layer.voxel(front).state, map::VoxelState::kOccupied);  // within a voxel of it
  ASSERT_EQ(layer.voxel(unknown).state, map::VoxelState::kUnknown);

  EXPECT_EQ(UnknownVolumeGain().voxel_gain(layer, unknown, layer.voxel(unknown), 2.5 * 2.5), 1.0);
  EXPECT_EQ(UnknownVolumeGain().voxel_gain(layer, surface, layer.voxel(surface), 2.0 * 2.0), 0.0);

  const double w = layer.voxel(surface).weight;
  const VoxelConfidenceGain confidence(0.4);
  EXPECT_EQ(confidence.voxel_gain(layer, surface, layer.voxel(surface), 2.0 * 2.0), 1.0)
      << "weight " << w << " is below the threshold";
  const map::VoxelSample confident{map::VoxelState::kOccupied, 0.0f, 0.4f};
  EXPECT_EQ(confidence.voxel_gain(layer, surface, confident, 2.0 * 2.0), 0.0);
  EXPECT_EQ(confidence.voxel_gain(layer, unknown, layer.voxel(unknown), 2.5 * 2.5), 1.0);

  const ReconstructionGain reconstruction(0.01);
  const double eta = ReconstructionGain::impact_factor(w, 2.0 * 2.0);
  // One frame from 2 m gave the voxel w = 1/4: a second such frame would
  // halve its error, eta = 1/2.
  EXPECT_NEAR(eta, 1.0 / (1.0 + 4.0 * w), 1e-9);
  EXPECT_NEAR(eta, 0.5, 0.05);
  EXPECT_NEAR(reconstruction.voxel_gain(layer, surface, layer.voxel(surface), 2.0 * 2.0),
              (eta - 0.01) / 0.99, 1e-9);
  const map::VoxelIndex deep = layer.grid().voxel_of({2.85, 0.05, 0.05});
  EXPECT_EQ(reconstruction.voxel_gain(layer, deep, layer.voxel(deep), 2.8 * 2.8), 0.0)
      << "unknown voxels away from any surface do not count";
  // The first unknown voxel behind the observed surface counts one.
  map::VoxelIndex behind = surface;
  while (layer.voxel(behind).state != map::VoxelState::kUnknown) behind.x() += 1;
  ASSERT_EQ(layer.voxel(behind - map::VoxelIndex(1, 0, 0)).state, map::VoxelState::kOccupied);
  EXPECT_EQ(reconstruction.voxel_gain(layer, behind, layer.voxel(behind), 2.3 * 2.3), 1.0);
  // A surface seen so often that its impact factor is below eta_min counts
  // nothing.
  const map::VoxelSample settled{map::VoxelState::kOccupied, 0.0f, 100.0f};
  ASSERT_LT(ReconstructionGain::impact_factor(settled.weight, 2.0 * 2.0), 0.01);
  EXPECT_EQ(reconstruction.voxel_gain(layer, surface, settled, 2.0 * 2.0), 0.0);
  // A surface voxel next to unknown space is a surface frontier.
  map::VoxelIndex frontier = surface;
  for (int dx = 0; dx < 4; ++dx) {
    const map::VoxelIndex v = surface + map::VoxelIndex(dx, 0, 0);
    if (layer.voxel(v).state == map::VoxelState::kOccupied &&
        layer.voxel(v + map::VoxelIndex(1, 0, 0)).state == map::VoxelState::kUnknown) {
      frontier = v;
    }
  }
  EXPECT_EQ(SurfaceFrontierGain().voxel_gain(layer, frontier, layer.voxel(frontier), 2.0 * 2.0),
            1.0);
  EXPECT_EQ(SurfaceFrontierGain().voxel_gain(layer, unknown, layer.voxel(unknown), 2.5 * 2.5), 0.0);
}

}  // namespace
}  // namespace ipp::planning
