#pragma once

#include <octomap/OcTree.h>

#include <optional>
#include <string>

#include "depth_frame.h"
#include "obstacle_snapshot.h"
#include "stop_request.h"

namespace ipp::map {

enum class OctomapFormat { kBinary, kFull };  // .bt, .ot

// An OctoMap occupancy tree fed from the same frames as the TSDF, for tools
// that speak OctoMap (octovis, ROS). Points go in with discretize=true: rays
// ending in the same voxel are cast once.
class OccupancyLayer {
 public:
  // How many voxels from the origin along each axis OctoMap's keys reach;
  // beyond, points are refused or, in discretised insertion, wrap round to
  // the far side.
  static constexpr double kReachVoxels = 32767.0;

  explicit OccupancyLayer(double resolution_m) : tree_(resolution_m) {}

  // A TSDF's observed voxels as a tree at the voxel size (occupied and free
  // at OctoMap's clamping bounds, unknown left out): an export for maps that
  // keep no OctoMap layer of their own; none where `stop` ended it early.
  static std::optional<OccupancyLayer> from_obstacles(const ObstacleSnapshot& obstacles,
                                                      const StopRequest& stop = {});

  void integrate(const DepthFrame& frame);

  // .bt (maximum-likelihood occupancy, written without pruning the live
  // tree) or .ot (full probabilities).
  std::string serialise(OctomapFormat format) const;

  const octomap::OcTree& tree() const { return tree_; }

 private:
  octomap::OcTree tree_;
};

}  // namespace ipp::map
