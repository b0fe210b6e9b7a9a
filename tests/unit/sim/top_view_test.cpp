#include "sim_backend/top_view.h"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <string>

namespace ipp::sim {
namespace {

// A block 1 m tall off-centre in both x and y, and a roof from 1.8 to 3 m
// over one corner, above a region 2 m tall: no floor.
std::string world_file() {
  const std::string path = ::testing::TempDir() + "/top_view_world.xml";
  std::ofstream(path) << "<mujoco><worldbody>"
                      << "<geom type=\"box\" pos=\"1 -2 0.5\" size=\"0.25 0.25 0.5\"/>"
                      << "<geom type=\"box\" pos=\"-2 2 2.4\" size=\"0.4 0.4 0.6\"/>"
                      << "</worldbody></mujoco>";
  return path;
}

TEST(TopView, HeightsAreThoseOfTheHighestSurfaceRowByRowFromMinY) {
  const MujocoWorld world(world_file());
  const Region region{{-2.5, -2.5, -0.5}, {2.5, 2.5, 2.0}};
  const HeightMap map = top_view(world, region, 0.25);
  ASSERT_EQ(map.columns, 20);
  ASSERT_EQ(map.rows, 20);
  ASSERT_EQ(map.heights.size(), 400u);
  EXPECT_DOUBLE_EQ(map.min_x, -2.5);
  EXPECT_DOUBLE_EQ(map.min_y, -2.5);
  const auto height = [&](int row, int column) {
    return map.heights[static_cast<std::size_t>(row) * map.columns + column];
  };
  // The cell centred at (1.125, -1.875): over the block's top.
  EXPECT_NEAR(height(2, 14), 1.0, 1e-6);
  // Rows and columns swapped: (-1.875, 1.125), over nothing.
  EXPECT_TRUE(std::isnan(height(14, 2)));
  EXPECT_TRUE(std::isnan(height(10, 10))) << "no floor: a ray down hits nothing";
  // Under the roof, whose underside lies inside the region: its top is
  // clipped to the region's.
  EXPECT_DOUBLE_EQ(height(17, 2), 2.0);
  int over_block = 0;
  for (const double h : map.heights) over_block += std::abs(h - 1.0) < 1e-6;
  EXPECT_EQ(over_block, 4) << "a 0.5 m block covers 2 x 2 cells of 0.25 m";
}

}  // namespace
}  // namespace ipp::sim
