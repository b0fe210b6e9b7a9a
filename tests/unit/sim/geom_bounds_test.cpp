#include "sim_backend/geom_bounds.h"

#include <gtest/gtest.h>

#include <cstdint>
#include <fstream>
#include <string>

#include "sim_backend/mujoco_world.h"

namespace ipp::sim {
namespace {

void expect_box(const std::optional<Eigen::AlignedBox3d>& box, const Eigen::Vector3d& min,
                const Eigen::Vector3d& max) {
  ASSERT_TRUE(box.has_value());
  EXPECT_TRUE(box->min().isApprox(min, 1e-6)) << box->min().transpose();
  EXPECT_TRUE(box->max().isApprox(max, 1e-6)) << box->max().transpose();
}

TEST(GeomBounds, HoldEachShapeAtItsPoseAndNoMore) {
  const std::string field = ::testing::TempDir() + "/bounds_field.bin";
  {
    std::ofstream out(field, std::ios::binary);
    const int32_t shape[2] = {2, 2};
    const float elevations[4] = {0.0f, 1.0f, 0.5f, 0.0f};
    out.write(reinterpret_cast<const char*>(shape), sizeof shape);
    out.write(reinterpret_cast<const char*>(elevations), sizeof elevations);
  }
  const std::string path = ::testing::TempDir() + "/bounds.xml";
  std::ofstream(path) << "<mujoco><asset>"
                         "<mesh name=\"wedge\" vertex=\"0 0 0  2 0 0  0 1 0  0 0 3\"/>"
                         "<hfield name=\"field\" file=\""
                      << field
                      << "\" size=\"2 1 4 0.5\"/></asset><worldbody>"
                         "<geom type=\"plane\" size=\"10 10 0.1\"/>"
                         "<geom type=\"box\" pos=\"1 2 3\" size=\"1 2 0.5\" euler=\"0 0 90\"/>"
                         "<geom type=\"capsule\" pos=\"0 0 1\" size=\"0.5 1\"/>"
                         "<geom type=\"hfield\" hfield=\"field\" pos=\"0 0 -1\"/>"
                         "<geom type=\"mesh\" mesh=\"wedge\" pos=\"5 5 0\"/>"
                         "</worldbody></mujoco>";
  MujocoWorld world(path);
  const mjModel* m = world.model();
  const mjData* d = world.data();
  EXPECT_FALSE(world_bounds(m, d, 0).has_value()) << "a plane is unbounded";
  // Turned a quarter round z: its x and y extents swap.
  expect_box(world_bounds(m, d, 1), {-1, 1, 2.5}, {3, 3, 3.5});
  expect_box(world_bounds(m, d, 2), {-0.5, -0.5, -0.5}, {0.5, 0.5, 2.5});
  // From its base, 0.5 m below its frame, to its highest elevation, 4 m
  // above it: not the sphere round it, nor symmetric about its frame.
  expect_box(world_bounds(m, d, 3), {-2, -1, -1.5}, {2, 1, 3});
  // MuJoCo moves a mesh's frame to its centre of mass and turns it along its
  // principal axes; its box in the world stays the vertices'.
  expect_box(world_bounds(m, d, 4), {5, 5, 0}, {7, 6, 3});
}

}  // namespace
}  // namespace ipp::sim
