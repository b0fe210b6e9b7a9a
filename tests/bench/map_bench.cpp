// ipp-bench-map: per-frame cost of each map stage on the same synthetic
// 640 x 480 frames, with OctoMap's discretized insertion of those frames as
// the baseline measured in the same run; then what exports of the map hold
// it for (copying out of it) against the rest of their work.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <functional>
#include <optional>
#include <utility>
#include <vector>

#include "map/distance_field.h"
#include "map/mesh_layer.h"
#include "map/occupancy_layer.h"
#include "map/ply_writer.h"
#include "map/tsdf_integrator.h"
#include "support/analytic_scene.h"

namespace {

using Clock = std::chrono::steady_clock;

double milliseconds(const std::function<void()>& work) {
  const auto start = Clock::now();
  work();
  return std::chrono::duration<double, std::milli>(Clock::now() - start).count();
}

double median(std::vector<double> values) {
  std::sort(values.begin(), values.end());
  return values[values.size() / 2];
}

struct Result {
  double tsdf_ms = 0;
  double distance_field_ms = 0;
  double mesh_ms = 0;
  double octomap_ms = 0;
  double bytes_per_voxel = 0;
  std::size_t blocks = 0;
  // Exports of the whole final map: the time they hold it (copying out of
  // it) and the rest. OctoMap: the obstacle states copied, then the .bt
  // built and written; mesh: the blocks copied and the meshes stored and
  // assembled, then the blocks meshed and the PLY written.
  double octomap_held_ms = 0;
  double octomap_rest_ms = 0;
  double mesh_held_ms = 0;
  double mesh_rest_ms = 0;
};

Result run(double voxel_size, double field_voxel_size,
           const std::vector<ipp::map::DepthFrame>& frames) {
  ipp::map::MapConfig config;
  config.voxel_size_m = voxel_size;
  ipp::map::TsdfLayer tsdf(config);
  ipp::map::TsdfIntegrator integrator;
  ipp::map::DistanceField field(
      tsdf, {.max_distance_m = 1.7, .unknown_is_obstacle = true, .voxel_size_m = field_voxel_size});
  ipp::map::MeshLayer mesh(tsdf);
  ipp::map::OccupancyLayer octomap(voxel_size, true, config.truncation_distance_m());
  std::vector<double> tsdf_ms, field_ms, mesh_ms, octomap_ms;
  for (const auto& frame : frames) {
    ipp::map::IntegrationResult result;
    tsdf_ms.push_back(milliseconds([&] { result = integrator.integrate(frame, tsdf); }));
    field_ms.push_back(
        milliseconds([&] { field.update(result.new_blocks, result.state_changes); }));
    mesh.mark_changed(result.updated_blocks);
    mesh_ms.push_back(milliseconds([&] { mesh.update(); }));
    octomap_ms.push_back(milliseconds([&] { octomap.integrate(frame); }));
  }
  Result out;
  out.tsdf_ms = median(tsdf_ms);
  out.distance_field_ms = median(field_ms);
  out.mesh_ms = median(mesh_ms);
  out.octomap_ms = median(octomap_ms);
  out.blocks = tsdf.block_count();
  out.bytes_per_voxel =
      static_cast<double>(tsdf.bytes()) / (tsdf.block_count() * ipp::map::kBlockVoxels);
  std::optional<ipp::map::ObstacleSnapshot> obstacles;
  out.octomap_held_ms = milliseconds([&] { obstacles.emplace(tsdf); });
  out.octomap_rest_ms = milliseconds([&] {
    ipp::map::OccupancyLayer::from_obstacles(*obstacles)
        ->serialise(ipp::map::OctomapFormat::kBinary);
  });
  ipp::map::MeshLayer exported(tsdf);
  exported.mark_changed(tsdf.block_indices());
  std::optional<ipp::map::MeshJob> job;
  const double taken_ms = milliseconds([&] { job.emplace(exported.take_job()); });
  const double meshed_ms = milliseconds([&] { ipp::map::MeshLayer::run(*job); });
  ipp::map::Mesh whole;
  const double stored_ms = milliseconds([&] {
    exported.store(std::move(*job));
    whole = exported.assemble();
  });
  out.mesh_held_ms = taken_ms + stored_ms;
  out.mesh_rest_ms = meshed_ms + milliseconds([&] { ipp::map::to_binary_ply(whole); });
  return out;
}

}  // namespace

int main() {
  const auto scene = ipp::testing::room_scene();
  const auto camera = ipp::testing::test_camera(640, 480);
  std::vector<ipp::map::DepthFrame> frames;
  for (const auto& pose : ipp::testing::room_viewpoints(24)) {
    frames.push_back(scene.render(camera, pose));
  }
  std::printf("ipp-bench-map: %zu frames of 640x480, 5 m range, room scene; median per frame\n",
              frames.size());
  std::printf("%-8s %9s %10s %12s %10s %12s %12s %8s %10s\n", "voxel_m", "field_m", "tsdf_ms",
              "distance_ms", "mesh_ms", "octomap_ms", "tsdf/octo", "blocks", "bytes/vox");
  // The service's default field voxel (0.10 m) at both map resolutions, then
  // a field as fine as the 0.05 m map for comparison.
  double ratio_at_10cm = 0.0;
  std::vector<std::pair<double, Result>> exports;
  for (const auto& [voxel, field_voxel] : {std::pair{0.10, 0.10}, {0.05, 0.10}, {0.05, 0.05}}) {
    const Result r = run(voxel, field_voxel, frames);
    const double ratio = r.tsdf_ms / r.octomap_ms;
    if (voxel == 0.10) ratio_at_10cm = ratio;
    if (voxel == field_voxel) exports.emplace_back(voxel, r);
    std::printf("%-8.2f %9.2f %10.2f %12.2f %10.2f %12.2f %12.3f %8zu %10.2f\n", voxel, field_voxel,
                r.tsdf_ms, r.distance_field_ms, r.mesh_ms, r.octomap_ms, ratio, r.blocks,
                r.bytes_per_voxel);
  }
  std::printf("\nexports of the whole final map: the time they hold it and the rest\n");
  std::printf("%-8s %8s %12s %12s %10s %12s %12s %10s\n", "voxel_m", "blocks", "octo_held_ms",
              "octo_rest_ms", "rest/held", "mesh_held_ms", "mesh_rest_ms", "rest/held");
  for (const auto& [voxel, r] : exports) {
    std::printf("%-8.2f %8zu %12.2f %12.2f %9.0fx %12.2f %12.2f %9.1fx\n", voxel, r.blocks,
                r.octomap_held_ms, r.octomap_rest_ms, r.octomap_rest_ms / r.octomap_held_ms,
                r.mesh_held_ms, r.mesh_rest_ms, r.mesh_rest_ms / r.mesh_held_ms);
  }
  std::printf("tsdf_over_octomap=%.3f\n", ratio_at_10cm);
  return 0;
}
