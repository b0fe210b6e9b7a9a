#include "occupancy_layer.h"

#include <cmath>
#include <sstream>
#include <stdexcept>

namespace ipp::map {

void OccupancyLayer::integrate(const DepthFrame& frame) {
  const auto& camera = frame.camera;
  const Eigen::Vector3d origin = frame.world_from_camera.translation();
  octomap::Pointcloud hits;
  octomap::Pointcloud misses;
  hits.reserve(frame.depth_m.size());
  // A miss is free up to the depth the TSDF carves it to: a ray along the
  // pixel ending half a voxel past it, in the voxel beyond, which OctoMap
  // takes for a hit (left out below).
  const double carved_depth = camera.max_range_m - truncation_m_;
  const double miss_depth = carved_depth + 0.5 * tree_.getResolution();
  for (int v = 0; v < camera.height; ++v) {
    for (int u = 0; u < camera.width; ++u) {
      const float depth = frame.depth_m[static_cast<std::size_t>(v) * camera.width + u];
      if (!(depth >= camera.min_range_m)) continue;
      const Eigen::Vector3d ray((u + 0.5 - camera.cx) / camera.fx,
                                (v + 0.5 - camera.cy) / camera.fy, 1.0);
      if (depth <= camera.max_range_m) {
        const Eigen::Vector3d p = frame.world_from_camera * (ray * depth);
        hits.push_back(static_cast<float>(p.x()), static_cast<float>(p.y()),
                       static_cast<float>(p.z()));
      } else if (carves_free_space_ && carved_depth > camera.min_range_m) {
        const Eigen::Vector3d p = frame.world_from_camera * (ray * miss_depth);
        misses.push_back(static_cast<float>(p.x()), static_cast<float>(p.y()),
                         static_cast<float>(p.z()));
      }
    }
  }
  const octomap::point3d sensor(static_cast<float>(origin.x()), static_cast<float>(origin.y()),
                                static_cast<float>(origin.z()));
  // One update for both, as OctoMap's own insertion makes of one scan: a
  // voxel a ray ends in is occupied, whatever other rays pass through it
  // (in two insertions, the misses beside an object's outline took from
  // its edge voxels).
  octomap::KeySet free_cells;
  octomap::KeySet occupied_cells;
  if (carves_free_space_) {
    tree_.computeDiscreteUpdate(hits, sensor, free_cells, occupied_cells, -1.0);
  } else {
    for (const auto& hit : hits) {
      octomap::OcTreeKey key;
      if (tree_.coordToKeyChecked(hit, key)) occupied_cells.insert(key);
    }
  }
  if (misses.size() > 0) {
    octomap::KeySet passed;
    octomap::KeySet none;
    tree_.computeDiscreteUpdate(misses, sensor, passed, none, -1.0);
    for (const auto& key : passed) {
      if (occupied_cells.count(key) == 0) free_cells.insert(key);
    }
  }
  // Nor is a voxel nearer than the camera's minimum range free: the TSDF
  // leaves those (planar depth of the centre) alone.
  const Eigen::Isometry3d camera_from_world = frame.world_from_camera.inverse();
  for (const auto& key : free_cells) {
    const octomap::point3d centre = tree_.keyToCoord(key);
    const Eigen::Vector3d seen =
        camera_from_world * Eigen::Vector3d(centre.x(), centre.y(), centre.z());
    if (seen.z() >= camera.min_range_m) tree_.updateNode(key, false);
  }
  for (const auto& key : occupied_cells) tree_.updateNode(key, true);
}

std::optional<OccupancyLayer> OccupancyLayer::from_obstacles(const ObstacleSnapshot& obstacles,
                                                             const StopRequest& stop) {
  const VoxelGrid& grid = obstacles.grid();
  // Built in place and returned by name alone: an OcTree has no move, and
  // a copy would double the export's time and memory.
  std::optional<OccupancyLayer> layer(std::in_place, grid.voxel_size(), false, 0.0);
  auto& tree = layer->tree_;
  const float occupied = tree.getClampingThresMaxLog();
  const float free = tree.getClampingThresMinLog();
  for (std::size_t block = 0; block < obstacles.block_count(); ++block) {
    if (block % kBlocksBetweenStopChecks == 0 && stop_requested(stop)) {
      layer.reset();
      return layer;
    }
    const VoxelIndex first = VoxelGrid::first_voxel_of(obstacles.block_index(block));
    for (int i = 0; i < kBlockVoxels; ++i) {
      const auto state = obstacles.state(block, i);
      if (state == VoxelState::kUnknown) continue;
      const Eigen::Vector3d c = grid.centre_of(first + VoxelGrid::local_of(i));
      // Lazy: inner nodes are updated once, at the end.
      tree.setNodeValue(octomap::point3d(static_cast<float>(c.x()), static_cast<float>(c.y()),
                                         static_cast<float>(c.z())),
                        state == VoxelState::kOccupied ? occupied : free, true);
    }
  }
  if (stop_requested(stop)) {
    layer.reset();
    return layer;
  }
  tree.updateInnerOccupancy();
  // Lossless, and what OctoMap's own updates do: free space merges into
  // large nodes, several times fewer than the TSDF's voxels.
  tree.prune();
  return layer;
}

std::string OccupancyLayer::serialise(OctomapFormat format) const {
  std::ostringstream out;
  const bool ok = format == OctomapFormat::kBinary ? tree_.writeBinaryConst(out) : tree_.write(out);
  if (!ok) throw std::runtime_error("octomap serialisation failed");
  return out.str();
}

}  // namespace ipp::map
