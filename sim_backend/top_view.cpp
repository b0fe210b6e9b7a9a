#include "top_view.h"

#include <cmath>
#include <limits>

namespace ipp::sim {

HeightMap top_view(const MujocoWorld& world, const Region& region, double cell_m) {
  HeightMap map;
  map.min_x = region.min.x();
  map.min_y = region.min.y();
  map.cell_m = cell_m;
  const Eigen::Vector3d extent = region.max - region.min;
  map.columns = std::max(1, static_cast<int>(std::ceil(extent.x() / cell_m)));
  map.rows = std::max(1, static_cast<int>(std::ceil(extent.y() / cell_m)));
  map.heights.assign(static_cast<std::size_t>(map.rows) * map.columns,
                     std::numeric_limits<double>::quiet_NaN());
  const double top = region.max.z();
  const Eigen::Vector3d down(0.0, 0.0, -1.0);
  for (int row = 0; row < map.rows; ++row) {
    for (int column = 0; column < map.columns; ++column) {
      const Eigen::Vector3d origin(map.min_x + (column + 0.5) * cell_m,
                                   map.min_y + (row + 0.5) * cell_m, top);
      // A ray starting inside a geom (a roof above the region) still sees
      // that geom's top: it is clipped to the region's top.
      if (inside_any_geom(world, origin)) {
        map.heights[static_cast<std::size_t>(row) * map.columns + column] = top;
        continue;
      }
      if (const auto distance = world.ray(origin, down)) {
        map.heights[static_cast<std::size_t>(row) * map.columns + column] = top - *distance;
      }
    }
  }
  return map;
}

}  // namespace ipp::sim
