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

  // `carves_free_space`: rays mark the voxels they pass through free, as in
  // the TSDF with MapConfig::free_space_carving (a pixel with nothing in
  // range up to one `truncation_m` short of the range in depth); without,
  // only the voxels they end in go in, occupied. Otherwise the layer would
  // grow where the TSDF, whose blocks the server's limits count, does not.
  OccupancyLayer(double resolution_m, bool carves_free_space, double truncation_m)
      : carves_free_space_(carves_free_space), truncation_m_(truncation_m), tree_(resolution_m) {}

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
  // Walks the tree: for statistics, not for every frame.
  std::size_t bytes() const { return tree_.memoryUsage(); }

 private:
  bool carves_free_space_;
  double truncation_m_;
  octomap::OcTree tree_;
};

}  // namespace ipp::map
