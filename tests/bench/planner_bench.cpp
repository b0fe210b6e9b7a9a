// ipp-bench-planner: gain evaluation (iterative against dense casting of the
// same viewpoints) in a half-mapped room and in mapped maze corridors, then
// the full update step on trees of several sizes and expansions per second
// in the room.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <functional>
#include <numbers>
#include <numeric>
#include <optional>
#include <random>
#include <set>
#include <vector>

#include "map/tsdf_integrator.h"
#include "map/volumetric_map.h"
#include "planning/planner.h"
#include "planning/visibility.h"
#include "support/analytic_scene.h"

namespace {

double cpu_now() {
  timespec now{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &now);
  return static_cast<double>(now.tv_sec) + 1e-9 * static_cast<double>(now.tv_nsec);
}

// CPU time, not wall time: on a shared machine the time other jobs take the
// core drops out (their use of the caches does not).
double seconds(const std::function<void()>& work) {
  const double start = cpu_now();
  work();
  return cpu_now() - start;
}

ipp::planning::PlanningSpace room_space() {
  ipp::planning::PlanningSpace space;
  space.bounds_min = {-5, -5, 0};
  space.bounds_max = {5, 5, 3};
  space.view.target_min = space.bounds_min;
  space.view.target_max = space.bounds_max;
  return space;
}

// The voxels found, or those of them in one state.
std::set<std::tuple<int, int, int>> as_set(std::span<const ipp::planning::VisibleVoxel> found,
                                           std::optional<ipp::map::VoxelState> state = {}) {
  std::set<std::tuple<int, int, int>> out;
  for (const auto& v : found) {
    if (!state || v.sample.state == *state) out.emplace(v.index.x(), v.index.y(), v.index.z());
  }
  return out;
}

// One row: time and voxel steps per viewpoint of both modes, the voxels
// dense casting finds per viewpoint (the unknown and occupied ones, which
// gains count; rays pass free ones unreported), and the share of them that
// iterative casting finds too, of all and of the occupied ones (the
// surfaces, which are thin and so the likelier to fall between rays).
void compare_casting(const char* scene, const ipp::map::TsdfLayer& tsdf,
                     const ipp::planning::ViewConfig& view,
                     const std::vector<Eigen::Vector3d>& viewpoints) {
  using ipp::planning::CastMode;
  const ipp::planning::VisibilityCaster caster(tsdf, view);
  // Each viewpoint is cast in both modes, in turn first, and each keeps its
  // fastest cast of the rounds: a shared machine slows one cast or another,
  // not one mode, and neither mode always finds the map warmed by the other.
  constexpr int kRounds = 7;
  // Reused from cast to cast, as a planner's evaluator does.
  ipp::planning::VisibilityCaster::Buffers buffers;
  std::size_t dense_steps = 0;
  std::size_t iterative_steps = 0;
  std::vector<double> dense_s(viewpoints.size(), INFINITY);
  std::vector<double> iterative_s(viewpoints.size(), INFINITY);
  for (int round = 0; round < kRounds; ++round) {
    for (std::size_t i = 0; i < viewpoints.size(); ++i) {
      std::size_t steps = 0;
      const auto time = [&](CastMode mode, std::vector<double>& fastest, std::size_t& total) {
        steps = 0;
        fastest[i] = std::min(fastest[i],
                              seconds([&] { caster.cast(viewpoints[i], mode, buffers, &steps); }));
        if (round == 0) total += steps;
      };
      if (round % 2 == 0) {
        time(CastMode::kDense, dense_s, dense_steps);
        time(CastMode::kIterative, iterative_s, iterative_steps);
      } else {
        time(CastMode::kIterative, iterative_s, iterative_steps);
        time(CastMode::kDense, dense_s, dense_steps);
      }
    }
  }
  const double dense_total_s = std::accumulate(dense_s.begin(), dense_s.end(), 0.0);
  const double iterative_total_s = std::accumulate(iterative_s.begin(), iterative_s.end(), 0.0);
  std::size_t dense_found = 0;
  std::size_t both_found = 0;
  std::size_t dense_occupied = 0;
  std::size_t both_occupied = 0;
  for (const auto& p : viewpoints) {
    const auto dense_view = caster.cast(p, CastMode::kDense, buffers);
    const auto dense = as_set(dense_view);
    const auto occupied = as_set(dense_view, ipp::map::VoxelState::kOccupied);
    const auto iterative = as_set(caster.cast(p, CastMode::kIterative, buffers));
    dense_found += dense.size();
    for (const auto& v : dense) both_found += iterative.contains(v);
    dense_occupied += occupied.size();
    for (const auto& v : occupied) both_occupied += iterative.contains(v);
  }
  const double n = static_cast<double>(viewpoints.size());
  std::printf("%-10s %5.0f %6d %12.3f %12.3f %12.0f %12.0f %9.0f %8.2fx %7.2f%% %9.2f%%\n", scene,
              view.subsampling, caster.ray_count(), 1e3 * dense_total_s / n,
              1e3 * iterative_total_s / n, dense_steps / n, iterative_steps / n, dense_found / n,
              dense_total_s / iterative_total_s, 100.0 * both_found / dense_found,
              100.0 * both_occupied / dense_occupied);
}

// 5 m cells with 0.2 m walls, 3 m high, each wall with a 2 m doorway in its
// middle, mapped from every cell centre looking round; viewpoints scattered
// over the cells.
struct Corridors {
  ipp::testing::AnalyticScene scene;
  std::vector<Eigen::Vector3d> viewpoints;
};
Corridors corridors() {
  Corridors out;
  out.scene.add(ipp::testing::make_floor(0.0));
  constexpr double kCell = 5.0;
  constexpr double kHalfWall = 0.1;
  for (int line = -2; line <= 2; ++line) {
    const double at = line * kCell;
    for (int cell = -2; cell < 2; ++cell) {
      const double from = cell * kCell;
      const double door = from + kCell / 2;
      for (const auto& [a, b] :
           {std::pair(from, door - 1.0), std::pair(door + 1.0, from + kCell)}) {
        out.scene.add(ipp::testing::make_box({at - kHalfWall, a, 0}, {at + kHalfWall, b, 3}));
        out.scene.add(ipp::testing::make_box({a, at - kHalfWall, 0}, {b, at + kHalfWall, 3}));
      }
    }
  }
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  for (int i = 0; i < 40; ++i) {
    out.viewpoints.emplace_back(-9 + 18 * unit(rng), -9 + 18 * unit(rng), 0.8 + 1.4 * unit(rng));
  }
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  // An optional argument caps the largest tree, for quick runs.
  const int largest = argc > 1 ? std::atoi(argv[1]) : 20000;
  const auto scene = ipp::testing::room_scene();
  ipp::map::VolumetricMap map(ipp::map::MapConfig{},
                              {.max_distance_m = 1.0, .unknown_is_obstacle = true});
  // Half the room mapped, so that gains are neither zero nor everything.
  const auto poses = ipp::testing::room_viewpoints(12);
  for (std::size_t i = 0; i < poses.size(); i += 2) {
    map.integrate(scene.render(ipp::testing::test_camera(640, 480), poses[i]));
  }
  map.distance_field().add_clearing_sphere({0, 0, 1.5}, 2.0);

  std::printf("ipp-bench-planner: voxel 0.10 m, range 5 m\n\n");
  std::vector<Eigen::Vector3d> viewpoints;
  for (int i = 0; i < 40; ++i) {
    viewpoints.emplace_back(-3.5 + 0.18 * i, -2.0 + 0.1 * (i % 7), 0.8 + 0.05 * (i % 11));
  }
  const Corridors maze = corridors();
  ipp::map::TsdfLayer maze_map(ipp::map::MapConfig{});
  for (int x = -2; x < 2; ++x) {
    for (int y = -2; y < 2; ++y) {
      const Eigen::Vector3d centre(5.0 * x + 2.5, 5.0 * y + 2.5, 1.5);
      for (int k = 0; k < 4; ++k) {
        const double yaw = k * std::numbers::pi / 2;
        const Eigen::Vector3d forward(std::cos(yaw), std::sin(yaw), 0);
        ipp::map::TsdfIntegrator().integrate(
            maze.scene.render(ipp::testing::test_camera(640, 480),
                              ipp::testing::look_at(centre, centre + forward)),
            maze_map);
      }
    }
  }
  // f_sub 1 is the paper's comparison (a ray per voxel at full range);
  // f_sub 3 is what the presets use.
  std::printf("gain evaluation, 40 viewpoints per scene: dense against iterative casting\n");
  std::printf("%-10s %5s %6s %12s %12s %12s %12s %9s %9s %8s %10s\n", "scene", "f_sub", "rays",
              "dense_ms", "iterative_ms", "dense_steps", "iter_steps", "voxels", "speed-up",
              "recall", "occupied");
  for (const double subsampling : {1.0, 3.0}) {
    ipp::planning::ViewConfig view = room_space().view;
    view.subsampling = subsampling;
    compare_casting("room", map.tsdf(), view, viewpoints);
    view.target_min = {-10, -10, 0};
    view.target_max = {10, 10, 3};
    compare_casting("corridors", maze_map, view, maze.viewpoints);
  }
  std::printf("\n");

  // Update step on trees of growing size.
  std::printf("%-8s %12s %12s %14s\n", "nodes", "grow_s", "update_ms", "expansions/s");
  double update_5k = 0.0;
  // The views the room was not mapped from.
  std::size_t next_unseen_pose = 1;
  for (const int size : {1000, 5000, 20000}) {
    if (size > largest) break;
    ipp::planning::PlannerConfig config;
    config.gain = ipp::planning::GainKind::kUnknownVolume;
    config.collision_radius_m = 0.4;
    config.max_tree_nodes = static_cast<uint32_t>(size);
    ipp::planning::Planner planner(config, map.tsdf(), map.distance_field(), room_space(), 1);
    planner.start({{0, 0, 1.5}, 0.0});
    // In budgets as a lock-step mission spends them: 30 expansions a
    // simulated second, segments of about two seconds.
    constexpr int kBudget = 60;
    int added = 0;
    const double grow_s = seconds([&] {
      for (int attempts = 0;
           planner.tree().size() < static_cast<std::size_t>(size) && attempts < size; ++attempts) {
        added += planner.expand(kBudget);
      }
    });
    planner.next();  // a root move, then a frame, and the update that takes both in
    map.integrate(scene.render(ipp::testing::test_camera(640, 480), poses[next_unseen_pose]));
    next_unseen_pose = (next_unseen_pose + 2) % poses.size();
    const double update_s = seconds([&] { planner.update(); });
    if (size == 5000) update_5k = 1e3 * update_s;
    std::printf("%-8zu %12.2f %12.2f %14.0f   ", planner.tree().size(), grow_s, 1e3 * update_s,
                added / grow_s);
    for (const char* stage : {"gain_marking", "feasibility_check", "value_pass", "rewiring"}) {
      const auto& stages = planner.timings().stages();
      const auto it = stages.find(stage);
      std::printf(" %s %.2f ms", stage, it == stages.end() ? 0.0 : 1e3 * it->second.total_s);
    }
    std::printf("\n");
  }
  std::printf("update_ms_5k=%.2f\n", update_5k);
  return 0;
}
