#include "volumetric_map.h"

namespace ipp::map {

VolumetricMap::VolumetricMap(const MapConfig& config, const DistanceFieldConfig& distance_config)
    : tsdf_(config),
      distance_field_(tsdf_, distance_config),
      mesh_(tsdf_),
      occupancy_(config.octomap_enabled ? std::make_unique<OccupancyLayer>(
                                              config.voxel_size_m, config.free_space_carving,
                                              config.truncation_distance_m())
                                        : nullptr) {}

IntegrationResult VolumetricMap::integrate(const DepthFrame& frame) {
  IntegrationResult result;
  {
    ScopedStageTimer timer(timings_, "tsdf_integration");
    result = integrator_.integrate(frame, tsdf_);
  }
  {
    ScopedStageTimer timer(timings_, "distance_field_update");
    distance_field_.update(result.new_blocks, result.state_changes);
  }
  mesh_.mark_changed(result.updated_blocks);
  if (occupancy_) {
    ScopedStageTimer timer(timings_, "octomap_insertion");
    occupancy_->integrate(frame);
  }
  ++frames_integrated_;
  return result;
}

MeshJob VolumetricMap::take_mesh_job() {
  return mesh_.take_job();
}

std::optional<Mesh> VolumetricMap::finish_mesh(MeshJob&& job) {
  const bool complete = job.complete();
  if (complete) timings_.record("mesh_update", job.seconds);
  mesh_.store(std::move(job));
  if (!complete) return std::nullopt;
  return mesh_.assemble();
}

MapStatistics VolumetricMap::statistics() const {
  MapStatistics stats;
  stats.blocks = tsdf_.block_count();
  stats.voxels = stats.blocks * kBlockVoxels;
  stats.tsdf_bytes = tsdf_.bytes();
  stats.distance_field_bytes = distance_field_.bytes();
  stats.occupancy_bytes = occupancy_ ? occupancy_->bytes() : 0;
  stats.frames_integrated = frames_integrated_;
  stats.mesh_triangles = mesh_.triangle_count();
  return stats;
}

}  // namespace ipp::map
