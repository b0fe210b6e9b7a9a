#pragma once

#include <vector>

#include "ground_truth.h"
#include "mujoco_world.h"

namespace ipp::sim {

// The world seen from above: the height of the highest geom surface over
// each cell of a grid, for plots of the flown path (the paper's Fig. 4).
struct HeightMap {
  double min_x = 0.0;
  double min_y = 0.0;
  double cell_m = 0.1;
  int columns = 0;  // along x
  int rows = 0;     // along y, row 0 at min_y
  // rows * columns heights in metres; NaN where a ray down hits nothing.
  std::vector<double> heights;
};

// Casts one ray down per cell from above `region`; heights above the region
// are clipped to its top.
HeightMap top_view(const MujocoWorld& world, const Region& region, double cell_m);

}  // namespace ipp::sim
