#pragma once

#include <Eigen/Core>

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "map/tsdf_layer.h"

namespace ipp::planning {

struct VisibleVoxel {
  map::VoxelIndex index;
  // The state; the distance and weight of occupied voxels only (zero for
  // the others), the surfaces the gains weigh: rays read the two state bits
  // alone of the voxels they pass through.
  map::VoxelSample sample;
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
  // The paper's iterative ray casting: rays are cast coarse to fine, and a
  // finer ray starts only where the rays cast before it have spread about a
  // voxel apart around it; it is not cast when they were all blocked before
  // that.
  kIterative,
};

// The voxels a viewpoint sees over the full circle of yaw (a camera with the
// configured vertical field of view turned all the way round), binned by the
// azimuth of their centres into yaw sections. Rays pass through free and
// unknown voxels and stop after the first occupied one, or once they leave
// the target region for good; the unknown and occupied voxels inside it are
// reported, each at most once, with the yaw section of its azimuth. Free
// voxels are not: no gain counts them (Gain), and leaving them out spares a
// record, and a visited bit, per free voxel a ray passes.
class VisibilityCaster {
 public:
  // A block of the map looked up for a cast (null where there is none).
  struct BlockSlot {
    const map::TsdfBlock* block = nullptr;
    bool looked_up = false;
  };
  // What a cast fills, kept by the caller from one cast to the next so that
  // their memory is reused (fresh megabytes per viewpoint cost page faults).
  struct Buffers {
    // Room for the visible voxels; a cast's come first.
    std::vector<VisibleVoxel> found;
    std::vector<uint64_t> visited;
    std::vector<double> blocked;
    std::vector<BlockSlot> blocks;
  };

  VisibilityCaster(const map::TsdfLayer& tsdf, const ViewConfig& config);

  // The visible voxels, in `buffers.found`. `voxel_steps`, when given, is
  // increased by the number of voxels the rays visited.
  std::span<const VisibleVoxel> cast(const Eigen::Vector3d& viewpoint, CastMode mode,
                                     Buffers& buffers, std::size_t* voxel_steps = nullptr) const;
  int ray_count() const { return static_cast<int>(rays_.size()); }

 private:
  class Visited;
  class BlockWindow;
  class BlockCursor;
  class StepAllowance;
  struct Ray;
  // The yaw section of the azimuth of a voxel's centre, and of a voxel a ray
  // enters from its one_border_from on.
  int section_of(const map::VoxelIndex& voxel, const Eigen::Vector3d& origin) const;
  int section_beside(const Ray& ray, const map::VoxelIndex& voxel,
                     const Eigen::Vector3d& origin) const;
  // The steps a ray at `index` along an axis can take along it before the
  // one that enters another block or enters or leaves the target.
  int free_steps(int axis, int index, int step) const;
  // Walks one ray from `start_m` to the range, adding the voxels it finds
  // to `found` after the first `found_count` and its steps to `voxel_steps`;
  // returns the distance at which it was blocked (or the range).
  template <CastMode kMode>
  double walk(const Eigen::Vector3d& origin, int ray_index, double start_m, Visited& visited,
              BlockCursor& cursor, std::vector<VisibleVoxel>& found, std::size_t& found_count,
              std::size_t& voxel_steps) const;
  // The rays coarse to fine, each from where its gap is a voxel wide, or
  // not at all where the rays around it were stopped before that.
  void cast_iterative(const Eigen::Vector3d& viewpoint, Visited& visited, BlockCursor& cursor,
                      std::vector<double>& blocked, std::vector<VisibleVoxel>& found,
                      std::size_t& found_count, std::size_t& steps) const;

  const map::TsdfLayer& tsdf_;
  ViewConfig config_;
  // The target's voxel index range.
  map::VoxelIndex target_first_;
  map::VoxelIndex target_last_;
  // In voxels, of the cube around the viewpoint every voxel a ray enters
  // lies in.
  int cube_radius_;
  // The most voxels a ray can enter within the range.
  std::size_t max_ray_steps_;
  // What a ray's walk needs that does not depend on the viewpoint.
  struct Ray {
    Eigen::Vector3d direction;  // unit
    // Ray length per voxel along each axis, in fixed point (to_fixed in
    // visibility.cpp).
    std::array<int64_t, 3> t_delta;
    Eigen::Vector3i step;  // voxel index step along each axis
    // The yaw section of the ray's azimuth, the one across its nearer
    // border and the normal of that border pointing into the ray's section.
    // From whole_section_from on, the centre of every voxel the ray enters
    // lies in the ray's section; from one_border_from on, in it or in the
    // one across, which the side of the border tells apart: azimuths are
    // computed only before.
    int section;
    int section_across;
    Eigen::Vector2d border_normal;
    // In fixed point.
    int64_t whole_section_from;
    int64_t one_border_from;
    // Where iterative casting starts the ray, and the rays before it that
    // surround it (-1 past the last).
    double start_m;
    std::array<int, 6> neighbours;
  };
  // Coarse to fine: the iterative order.
  std::vector<Ray> rays_;
  // Row by row: the dense order.
  std::vector<int> dense_order_;
};

}  // namespace ipp::planning
