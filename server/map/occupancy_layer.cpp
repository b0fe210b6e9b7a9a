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
  // A miss becomes a ray well past the range; OctoMap truncates it at
  // `max_range` and inserts its free part only. (OctoMap's range is
  // Euclidean, the camera's planar: at the image corners it carves a little
  // less far.)
  const double miss_length = 2.0 * camera.max_range_m;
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
      } else {
        const Eigen::Vector3d p = frame.world_from_camera * (ray.normalized() * miss_length);
        misses.push_back(static_cast<float>(p.x()), static_cast<float>(p.y()),
                         static_cast<float>(p.z()));
      }
    }
  }
  const octomap::point3d sensor(static_cast<float>(origin.x()), static_cast<float>(origin.y()),
                                static_cast<float>(origin.z()));
  tree_.insertPointCloud(hits, sensor, -1.0, false, true);
  if (misses.size() > 0) tree_.insertPointCloud(misses, sensor, camera.max_range_m, false, true);
}

std::string OccupancyLayer::serialise(OctomapFormat format) const {
  std::ostringstream out;
  const bool ok = format == OctomapFormat::kBinary ? tree_.writeBinaryConst(out) : tree_.write(out);
  if (!ok) throw std::runtime_error("octomap serialisation failed");
  return out.str();
}

}  // namespace ipp::map
