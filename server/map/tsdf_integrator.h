#pragma once

#include <vector>

#include "depth_frame.h"
#include "tsdf_layer.h"

namespace ipp::map {

// What one frame changed: the blocks it touched, the blocks it allocated and
// the voxels whose state as an obstacle (unknown / free / occupied) changed.
struct IntegrationResult {
  std::vector<BlockIndex> updated_blocks;
  std::vector<BlockIndex> new_blocks;
  std::vector<VoxelIndex> state_changes;
  std::size_t voxels_updated = 0;
};

// Projective TSDF integration (as in KinectFusion and nvblox): every voxel in
// the camera frustum is projected into the image and updated from the depth
// of its pixel, with the quadratic weight w = 1/z^2 of the paper's eq. (1)
// and the weighted average of eq. (2). Voxels up to one truncation distance
// behind the surface get a linearly dropping weight; voxels further behind are
// occluded and left alone. In front of the surface the distance is clamped to
// the truncation, which carves free space along the ray up to the measured
// depth (or, for pixels without a return within range, to max range less one
// truncation distance). Each voxel takes the depth interpolated at its exact
// projection, and the depth difference is scaled to the distance from the
// local surface plane (normal from neighbouring pixels), so that slanted
// surfaces keep their zero crossing. A voxel that holds a measured point
// gains surface evidence, one that the frame sees free loses it
// (VoxelClassifier).
//
// Projection rather than ray casting: each voxel is visited once instead of
// once per ray crossing it, and blocks are independent, so they are spread
// over the cores.
class TsdfIntegrator {
 public:
  IntegrationResult integrate(const DepthFrame& frame, TsdfLayer& layer) const;

  // The blocks in the box around the frame's view (its apex and far
  // corners), which integration looks at one by one; a double, since a
  // camera of tiny focal length spans more than any integer counts.
  static double view_box_blocks(const DepthFrame& frame, const TsdfLayer& layer);
  // Of the blocks integration looks at, those the layer lacks: at most the
  // blocks the frame adds (only those it updates are kept).
  static std::size_t blocks_new_to(const DepthFrame& frame, const TsdfLayer& layer);

 private:
  // The world-space box around the frame's view.
  struct ViewBox {
    Eigen::Vector3d low;
    Eigen::Vector3d high;
  };
  static ViewBox view_box(const DepthFrame& frame, const TsdfLayer& layer);
  // Blocks whose bounding sphere meets the camera frustum up to max range
  // plus truncation.
  static std::vector<BlockIndex> frustum_blocks(const DepthFrame& frame, const TsdfLayer& layer);
};

}  // namespace ipp::map
