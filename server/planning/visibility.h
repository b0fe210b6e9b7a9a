#pragma once

#include <Eigen/Core>

#include <cstdint>
#include <vector>

#include "map/tsdf_layer.h"

namespace ipp::planning {

struct VisibleVoxel {
  map::VoxelIndex index;
  map::VoxelSample sample;
  float distance_m;
  // The yaw section holding the azimuth of the voxel's centre.
  int section;
};

struct ViewConfig {
  double vertical_fov_rad = 73.7 * 3.14159265358979 / 180.0;
  double range_m = 5.0;
  int yaw_sections = 12;
  // f_sub: ray spacing at full range in voxels.
  double subsampling = 3.0;
  Eigen::Vector3d target_min = Eigen::Vector3d::Constant(-1e9);
  Eigen::Vector3d target_max = Eigen::Vector3d::Constant(1e9);
};

enum class CastMode {
  // Every ray from the viewpoint.
  kDense,
  // The paper's iterative ray casting: a ray starts only where its neighbours
  // of the next coarser level have spread one voxel apart, and is not cast
  // when all four of them were blocked before that.
  kIterative,
};

// The voxels a viewpoint sees over the full circle of yaw (a camera with the
// configured vertical field of view turned all the way round), binned by the
// azimuth of their centres into yaw sections. Rays pass through free and
// unknown voxels and stop after the first occupied one, or once they leave
// the target region for good; only voxels inside it are reported, each at
// most once, with the yaw section of its azimuth.
class VisibilityCaster {
 public:
  VisibilityCaster(const map::TsdfLayer& tsdf, const ViewConfig& config);

  // `voxel_steps`, when given, receives the number of voxels the rays visited.
  std::vector<VisibleVoxel> cast(const Eigen::Vector3d& viewpoint, CastMode mode,
                                 std::size_t* voxel_steps = nullptr) const;
  int ray_count() const { return azimuth_steps_ * elevation_steps_; }

 private:
  // Walks one ray from `start_m` to the range; returns the distance at which
  // it was blocked (or the range).
  class Visited;
  double walk(const Eigen::Vector3d& origin, const Eigen::Vector3d& direction, double start_m,
              Visited& visited, std::vector<VisibleVoxel>& found, std::size_t* voxel_steps) const;

  const map::TsdfLayer& tsdf_;
  ViewConfig config_;
  map::VoxelIndex target_first_;
  map::VoxelIndex target_last_;
  int azimuth_steps_;
  int elevation_steps_;
  int levels_;
};

}  // namespace ipp::planning
