#pragma once

#include <memory>
#include <optional>
#include <string>

#include "distance_field.h"
#include "mesh_layer.h"
#include "occupancy_layer.h"
#include "stage_timings.h"
#include "tsdf_integrator.h"
#include "tsdf_layer.h"

namespace ipp::map {

struct MapStatistics {
  std::size_t blocks = 0;
  std::size_t voxels = 0;
  std::size_t tsdf_bytes = 0;
  std::size_t distance_field_bytes = 0;
  std::size_t occupancy_bytes = 0;  // the OctoMap layer's, where there is one
  std::size_t frames_integrated = 0;
  std::size_t mesh_triangles = 0;
};

// A session's map: the TSDF with its distance field, mesh and OctoMap layers,
// all fed by the same frames. Not thread-safe: the owner serialises access.
class VolumetricMap {
 public:
  VolumetricMap(const MapConfig& config, const DistanceFieldConfig& distance_config);
  // The distance field and the mesh hold the TSDF layer by reference.
  VolumetricMap(const VolumetricMap&) = delete;
  VolumetricMap& operator=(const VolumetricMap&) = delete;

  // Integrates the frame into every layer (the mesh is refreshed lazily).
  IntegrationResult integrate(const DepthFrame& frame);
  // What integrating the frame would take, to check against limits first:
  // the blocks in the box around its view, and the blocks it would add.
  double view_box_blocks(const DepthFrame& frame) const {
    return TsdfIntegrator::view_box_blocks(frame, tsdf_);
  }
  std::size_t blocks_new_to(const DepthFrame& frame) const {
    return TsdfIntegrator::blocks_new_to(frame, tsdf_);
  }

  const TsdfLayer& tsdf() const { return tsdf_; }
  const DistanceField& distance_field() const { return distance_field_; }
  DistanceField& distance_field() { return distance_field_; }
  const OccupancyLayer* occupancy() const { return occupancy_.get(); }

  // The mesh after re-meshing what changed since the last one, in three
  // steps so that the map need not be held while the blocks are meshed:
  // take_mesh_job(), MeshLayer::run(job) and finish_mesh(job); none where
  // the run was stopped (what it meshed is kept, the rest stays marked).
  MeshJob take_mesh_job();
  std::optional<Mesh> finish_mesh(MeshJob&& job);
  MapStatistics statistics() const;
  const StageTimings& timings() const { return timings_; }

 private:
  TsdfLayer tsdf_;
  TsdfIntegrator integrator_;
  DistanceField distance_field_;
  MeshLayer mesh_;
  std::unique_ptr<OccupancyLayer> occupancy_;
  StageTimings timings_;
  std::size_t frames_integrated_ = 0;
};

}  // namespace ipp::map
