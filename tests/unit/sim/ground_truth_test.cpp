#include "sim_backend/ground_truth.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <fstream>
#include <functional>
#include <numbers>
#include <string>
#include <vector>

namespace ipp::sim {
namespace {

std::string world_file(const std::string& name, const std::string& body) {
  const std::string path = ::testing::TempDir() + "/" + name;
  std::ofstream(path) << "<mujoco><asset><mesh name=\"tetra\" vertex=\"0 0 0 1 0 0 0 1 0 0 0 1\"/>"
                      << "</asset><worldbody>" << body << "</worldbody></mujoco>";
  return path;
}

const Region kAroundOrigin{{-2.5, -2.5, -0.5}, {2.5, 2.5, 2.5}};

TEST(GroundTruth, SurfacePointsLieOnTheSurfaceAtTheRequestedDensity) {
  MujocoWorld world(
      world_file("gt_sphere.xml", "<geom type=\"sphere\" pos=\"1 2 3\" size=\"0.5\"/>"));
  const auto truth = sample_ground_truth(world, {{0, 1, 2}, {2, 3, 4}}, {0.05, 0.05}, 1);
  const double expected = 4 * std::numbers::pi * 0.25 / (0.05 * 0.05);
  EXPECT_NEAR(truth.surface_points.size(), expected, 0.1 * expected);
  for (const auto& p : truth.surface_points) {
    EXPECT_NEAR((p - Eigen::Vector3d(1, 2, 3)).norm(), 0.5, 1e-9);
  }
}

TEST(GroundTruth, EllipsoidPointsAreAsDenseAtTheEndsOfEveryAxis) {
  // Axes 0.6, 0.3 and 0.4 m: points of a scaled sphere would lie twice as
  // dense at the ends of the x axis as at those of the y axis. Density by
  // the mean distance to the nearest point, over the points near each end.
  MujocoWorld world(
      world_file("gt_ellipsoid.xml", "<geom type=\"ellipsoid\" size=\"0.6 0.3 0.4\"/>"));
  const auto truth = sample_ground_truth(world, kAroundOrigin, {0.02, 0.05}, 1);
  const auto& points = truth.surface_points;
  ASSERT_GT(points.size(), 5000u);
  const auto mean_spacing_near = [&](int axis, double from) {
    double sum = 0.0;
    int count = 0;
    for (const auto& p : points) {
      if (std::abs(p[axis]) < from) continue;
      double nearest = INFINITY;
      for (const auto& q : points) {
        if (&q != &p) nearest = std::min(nearest, (q - p).squaredNorm());
      }
      sum += std::sqrt(nearest);
      ++count;
    }
    EXPECT_GT(count, 50) << "axis " << axis;
    return sum / count;
  };
  const double at_x = mean_spacing_near(0, 0.57);
  const double at_y = mean_spacing_near(1, 0.285);
  EXPECT_NEAR(at_x / at_y, 1.0, 0.1) << at_x << " m apart at x, " << at_y << " at y";
}

TEST(GroundTruth, SurfacesThatNeedTooManyPointsAreAnErrorNotAnAllocation) {
  // A kilometre-wide slab, of which the target holds a corner: its points
  // are drawn over the whole surface.
  MujocoWorld world(
      world_file("gt_slab.xml", "<geom type=\"box\" pos=\"0 0 -1\" size=\"500 500 1\"/>"));
  GroundTruthSpacing spacing{0.05, 0.5};
  spacing.max_surface_draws = 1e6;
  try {
    sample_ground_truth(world, {{0, 0, -0.5}, {2, 2, 1}}, spacing, 1);
    FAIL() << "no error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("need more than 1e+06 points at 0.05 m apart"),
              std::string::npos)
        << e.what();
  }
  spacing.surface_m = 5.0;
  EXPECT_FALSE(
      sample_ground_truth(world, {{0, 0, -0.5}, {2, 2, 1}}, spacing, 1).free_points.empty());
}

TEST(GroundTruth, BuriedSurfacesAndTheOutsideOfTheTargetAreLeftOut) {
  MujocoWorld world(world_file("gt_nested.xml",
                               "<geom type=\"box\" size=\"1 1 1\"/>"
                               "<geom type=\"box\" size=\"0.3 0.3 0.3\" euler=\"0 0 20\"/>"));
  const Region half{{0, -2, -2}, {2, 2, 2}};
  const auto truth = sample_ground_truth(world, half, {0.05, 0.05}, 2);
  ASSERT_FALSE(truth.surface_points.empty());
  for (const auto& p : truth.surface_points) {
    EXPECT_NEAR(p.cwiseAbs().maxCoeff(), 1.0, 1e-9) << "only the outer box shows";
    EXPECT_GE(p.x(), 0.0);
  }
  // Half the outer box's area: 3 faces of 4 m^2 minus... the x = 1 face whole, four faces half.
  const double area = 4.0 + 4 * 2.0;
  EXPECT_NEAR(truth.surface_points.size(), area / 0.0025, 0.1 * area / 0.0025);
  for (const auto& p : truth.free_points) {
    EXPECT_FALSE(p.cwiseAbs().maxCoeff() < 1.0) << p.transpose();
    EXPECT_TRUE(half.contains(p));
  }
  const double free_volume = 2 * 4 * 4 - 1.0 * 2 * 2;  // less the half of the box in the region
  EXPECT_NEAR(truth.free_points.size(), free_volume / 0.05 / 0.05 / 0.05,
              0.05 * free_volume / 1.25e-4);
}

TEST(GroundTruth, EveryGeomTypeYieldsSurfacePoints) {
  const std::vector<std::string> geoms = {
      "<geom type=\"plane\" size=\"2 2 0.1\"/>",
      "<geom type=\"box\" size=\"0.5 0.2 0.3\" pos=\"0 0 1\"/>",
      "<geom type=\"sphere\" size=\"0.4\" pos=\"0 0 1\"/>",
      "<geom type=\"cylinder\" size=\"0.3 0.5\" pos=\"0 0 1\"/>",
      "<geom type=\"capsule\" size=\"0.3 0.5\" pos=\"0 0 1\"/>",
      "<geom type=\"ellipsoid\" size=\"0.3 0.5 0.4\" pos=\"0 0 1\"/>",
      "<geom type=\"mesh\" mesh=\"tetra\" pos=\"0 0 1\"/>"};
  for (std::size_t i = 0; i < geoms.size(); ++i) {
    MujocoWorld world(world_file("gt_type" + std::to_string(i) + ".xml", geoms[i]));
    const auto truth = sample_ground_truth(world, kAroundOrigin, {0.05, 0.05}, 3);
    EXPECT_GT(truth.surface_points.size(), 100u) << geoms[i];
    EXPECT_GT(truth.free_points.size(), 100000u) << geoms[i];
    for (const auto& p : truth.surface_points) {
      EXPECT_FALSE(inside_any_geom(world, p, 1e-6)) << geoms[i];
    }
  }
}

TEST(GroundTruth, PointsOfEachPrimitiveLieOnItsSurfaceSpreadByArea) {
  // Each primitive's surface by its own equation, and the share of its area
  // on one part of it (the caps, the ends, the top), against which the
  // points' share is checked.
  struct Primitive {
    std::string geom;
    std::function<double(const Eigen::Vector3d&)> off_surface;  // 0 on it
    std::function<bool(const Eigen::Vector3d&)> on_part;
    double part_share;
  };
  const double pi = std::numbers::pi;
  const auto radial = [](const Eigen::Vector3d& p) { return p.head<2>().norm(); };
  const std::vector<Primitive> primitives = {
      {"<geom type=\"box\" size=\"0.5 0.2 0.3\" pos=\"0 0 1\"/>",
       [](const Eigen::Vector3d& p) {
         return std::max(
                    {std::abs(p.x()) / 0.5, std::abs(p.y()) / 0.2, std::abs(p.z() - 1) / 0.3}) -
                1.0;
       },
       [](const Eigen::Vector3d& p) { return std::abs(p.z() - 1.3) < 1e-9; },
       (1.0 * 0.4) / (2 * (1.0 * 0.4 + 1.0 * 0.6 + 0.4 * 0.6))},
      {"<geom type=\"sphere\" size=\"0.4\" pos=\"0 0 1\"/>",
       [](const Eigen::Vector3d& p) { return (p - Eigen::Vector3d(0, 0, 1)).norm() - 0.4; },
       [](const Eigen::Vector3d& p) { return p.z() > 1.2; }, 0.25},  // a cap of height r/2
      {"<geom type=\"cylinder\" size=\"0.3 0.5\" pos=\"0 0 1\"/>",
       [&](const Eigen::Vector3d& p) {
         const double side = std::abs(radial(p) - 0.3) + std::max(0.0, std::abs(p.z() - 1) - 0.5);
         const double cap = std::abs(std::abs(p.z() - 1) - 0.5) + std::max(0.0, radial(p) - 0.3);
         return std::min(side, cap);
       },
       [](const Eigen::Vector3d& p) { return std::abs(std::abs(p.z() - 1) - 0.5) < 1e-9; },
       (2 * pi * 0.09) / (2 * pi * 0.09 + 2 * pi * 0.3 * 1.0)},
      {"<geom type=\"capsule\" size=\"0.3 0.5\" pos=\"0 0 1\"/>",
       [](const Eigen::Vector3d& p) {
         const double along = std::clamp(p.z(), 0.5, 1.5);
         return (p - Eigen::Vector3d(0, 0, along)).norm() - 0.3;
       },
       [](const Eigen::Vector3d& p) { return std::abs(p.z() - 1) > 0.5; },
       (4 * pi * 0.09) / (4 * pi * 0.09 + 2 * pi * 0.3 * 1.0)},
      {"<geom type=\"ellipsoid\" size=\"0.3 0.5 0.4\" pos=\"0 0 1\"/>",
       [](const Eigen::Vector3d& p) {
         return Eigen::Vector3d(p.x() / 0.3, p.y() / 0.5, (p.z() - 1) / 0.4).norm() - 1.0;
       },
       [](const Eigen::Vector3d& p) { return p.z() > 1.0; }, 0.5}};
  for (std::size_t i = 0; i < primitives.size(); ++i) {
    const Primitive& primitive = primitives[i];
    SCOPED_TRACE(primitive.geom);
    MujocoWorld world(world_file("gt_primitive" + std::to_string(i) + ".xml", primitive.geom));
    const auto truth = sample_ground_truth(world, kAroundOrigin, {0.02, 0.5}, 5);
    ASSERT_GT(truth.surface_points.size(), 1000u);
    std::size_t on_part = 0;
    for (const auto& p : truth.surface_points) {
      EXPECT_NEAR(primitive.off_surface(p), 0.0, 1e-6) << p.transpose();
      on_part += primitive.on_part(p);
    }
    EXPECT_NEAR(static_cast<double>(on_part) / truth.surface_points.size(), primitive.part_share,
                0.03);
  }
}

TEST(GroundTruth, SurfacesPressedAgainstAnotherGeomAreLeftOut) {
  // A block standing on the ground with a slab against its +x face: neither
  // its footprint, nor the ground under it, nor the faces the slab and the
  // block press together can be seen.
  MujocoWorld world(world_file("gt_contact.xml",
                               "<geom type=\"plane\" size=\"3 3 0.1\"/>"
                               "<geom type=\"box\" size=\"1 1 1\" pos=\"0 0 1\"/>"
                               "<geom type=\"box\" size=\"0.1 1 0.5\" pos=\"1.1 0 0.5\"/>"));
  const auto truth = sample_ground_truth(world, {{-3, -3, -1}, {3, 3, 3}}, {0.05, 0.05}, 4);
  std::size_t upper_face = 0;
  for (const auto& p : truth.surface_points) {
    const bool within_footprint = std::abs(p.x()) < 1.0 && std::abs(p.y()) < 1.0;
    EXPECT_FALSE(within_footprint && p.z() < 1e-9) << p.transpose();
    const bool on_contact = std::abs(p.x() - 1.0) < 1e-9 && std::abs(p.y()) < 1.0;
    EXPECT_FALSE(on_contact && p.z() < 1.0) << p.transpose();
    if (on_contact) ++upper_face;
  }
  // The block's +x face above the slab still shows: 2 x 1 m^2.
  EXPECT_NEAR(upper_face, 2.0 / 0.0025, 0.1 * 2.0 / 0.0025);
}

// A mesh building hides the ground under it and holds no free space, as a
// box would.
TEST(GroundTruth, AMeshHidesTheGroundUnderItAndHoldsNoFreeSpace) {
  const std::string path = ::testing::TempDir() + "/gt_mesh_block.xml";
  std::ofstream(path) << "<mujoco><asset><mesh name=\"block\" vertex=\"-0.5 -0.5 0  0.5 -0.5 0  "
                         "-0.5 0.5 0  0.5 0.5 0  -0.5 -0.5 1  0.5 -0.5 1  -0.5 0.5 1  0.5 0.5 1\"/>"
                         "</asset><worldbody><geom type=\"plane\" size=\"3 3 0.1\"/>"
                         "<geom type=\"mesh\" mesh=\"block\" euler=\"0 0 30\"/>"
                         "</worldbody></mujoco>";
  MujocoWorld world(path);
  const auto truth = sample_ground_truth(world, {{-2, -2, -0.5}, {2, 2, 2}}, {0.05, 0.05}, 6);
  // In the block's own frame, turned 30 degrees about z.
  const Eigen::Matrix3d to_block =
      Eigen::AngleAxisd(-std::numbers::pi / 6, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  const auto within_footprint = [&](const Eigen::Vector3d& p) {
    return (to_block * p).head<2>().cwiseAbs().maxCoeff() < 0.5 - 1e-6;
  };
  std::size_t top = 0;
  for (const auto& p : truth.surface_points) {
    EXPECT_FALSE(within_footprint(p) && p.z() < 1e-9) << p.transpose();
    top += p.z() > 1.0 - 1e-6;
  }
  EXPECT_NEAR(top, 1.0 / 0.0025, 0.1 * 1.0 / 0.0025) << "the block's top still shows";
  for (const auto& p : truth.free_points) {
    EXPECT_FALSE(within_footprint(p) && p.z() > 0.0 && p.z() < 1.0) << p.transpose();
  }
}

// A hill of a height field: three by three points, the middle one raised.
// A world of one height field `name` from a `columns` x `rows` grid of
// elevations (row by row, in [0, 1]), with the geom's own attributes.
std::string height_field_world(const std::string& name, int columns, int rows,
                               const std::vector<float>& elevations, const std::string& size,
                               const std::string& geom_attributes = "") {
  const std::string data = ::testing::TempDir() + "/" + name + ".bin";
  {
    std::ofstream out(data, std::ios::binary);
    const int32_t shape[2] = {rows, columns};
    out.write(reinterpret_cast<const char*>(shape), sizeof shape);
    out.write(reinterpret_cast<const char*>(elevations.data()),
              static_cast<std::streamsize>(elevations.size() * sizeof(float)));
  }
  const std::string path = ::testing::TempDir() + "/" + name + ".xml";
  std::ofstream(path) << "<mujoco><asset><hfield name=\"field\" file=\"" << data << "\" size=\""
                      << size << "\"/></asset><worldbody><geom type=\"hfield\" hfield=\"field\" "
                      << geom_attributes << "/></worldbody></mujoco>";
  return path;
}

TEST(GroundTruth, AHeightFieldHoldsNoFreeSpaceBelowItsSurface) {
  MujocoWorld world(
      height_field_world("gt_hill", 3, 3, {0, 0, 0, 0, 1, 0, 0, 0, 0}, "1 1 0.5 0.1"));
  EXPECT_TRUE(inside_any_geom(world, {0, 0, 0.4}));
  EXPECT_FALSE(inside_any_geom(world, {0, 0, 0.6}));
  EXPECT_TRUE(inside_any_geom(world, {0.9, -0.9, -0.05}));
  EXPECT_FALSE(inside_any_geom(world, {0.9, -0.9, 0.05}));
  EXPECT_FALSE(inside_any_geom(world, {0, 0, -0.2})) << "below its base";
  const auto truth = sample_ground_truth(world, {{-1, -1, 0}, {1, 1, 1}}, {0.05, 0.05}, 7);
  std::size_t under = 0;
  for (const auto& p : truth.free_points) {
    // The hill's surface is highest, 0.5 m, at its middle.
    under += p.head<2>().norm() < 0.1 && p.z() < 0.4;
  }
  EXPECT_EQ(under, 0u);
  EXPECT_LT(truth.free_points.size(), 4.0 / 1.25e-4) << "some of the box is hill";
}

// Against MuJoCo's own ray casting, which meets the triangles the camera
// draws: a height field whose cells' two diagonals give different surfaces,
// turned and lifted, so that its frame counts too.
TEST(GroundTruth, AHeightFieldsSurfaceIsWhereMujocosRaysMeetIt) {
  constexpr int kColumns = 4;
  constexpr int kRows = 3;
  const std::vector<float> elevations = {0.0f, 1.0f, 0.2f, 0.6f, 0.9f, 0.1f,
                                         0.7f, 0.3f, 0.4f, 0.0f, 0.8f, 0.5f};
  const Eigen::Vector3d half(1.5, 1.0, 0.6);  // x, y and the top's height
  constexpr double kBase = 0.2;
  MujocoWorld world(height_field_world("gt_terrain", kColumns, kRows, elevations, "1.5 1 0.6 0.2",
                                       "pos=\"1 2 3\" euler=\"0 0 40\""));
  const Eigen::Vector3d origin(1, 2, 3);
  const Eigen::Matrix3d rotation =
      Eigen::AngleAxisd(40.0 * std::numbers::pi / 180.0, Eigen::Vector3d::UnitZ())
          .toRotationMatrix();
  const auto world_point = [&](const Eigen::Vector3d& local) { return origin + rotation * local; };

  const Region target{{-5, -5, 0}, {5, 7, 6}};
  const auto truth = sample_ground_truth(world, target, {0.02, 0.2}, 3);
  // The top's area, triangle by triangle, each cell cut from (c, r) to
  // (c + 1, r + 1) as MuJoCo cuts it; and the sides' area.
  const auto grid_point = [&](int r, int c) {
    return Eigen::Vector3d(half.x() * (2.0 * c / (kColumns - 1) - 1.0),
                           half.y() * (2.0 * r / (kRows - 1) - 1.0),
                           half.z() * elevations[r * kColumns + c]);
  };
  double top_area = 0.0;
  for (int r = 0; r + 1 < kRows; ++r) {
    for (int c = 0; c + 1 < kColumns; ++c) {
      const Eigen::Vector3d diagonal = grid_point(r + 1, c + 1) - grid_point(r, c);
      top_area += 0.5 * diagonal.cross(grid_point(r, c + 1) - grid_point(r, c)).norm() +
                  0.5 * diagonal.cross(grid_point(r + 1, c) - grid_point(r, c)).norm();
    }
  }
  int top = 0;
  int sides = 0;
  int base = 0;
  for (const auto& p : truth.surface_points) {
    const Eigen::Vector3d local = rotation.transpose() * (p - origin);
    const bool on_side = std::abs(std::abs(local.x()) - half.x()) < 1e-9 ||
                         std::abs(std::abs(local.y()) - half.y()) < 1e-9;
    if (std::abs(local.z() + kBase) < 1e-9) {
      ++base;
    } else if (on_side) {
      ++sides;
    } else {
      ++top;
      // Straight down from just above, MuJoCo's ray meets the field at the
      // point.
      const Eigen::Vector3d down = -(rotation * Eigen::Vector3d::UnitZ());
      const auto hit = world.ray(p - 0.05 * down, down);
      ASSERT_TRUE(hit.has_value()) << local.transpose();
      EXPECT_NEAR(*hit, 0.05, 1e-6) << local.transpose();
    }
  }
  const double per_point = 0.02 * 0.02;
  EXPECT_NEAR(top, top_area / per_point, 0.05 * top_area / per_point);
  EXPECT_GT(sides, 0);
  EXPECT_NEAR(base, 4 * half.x() * half.y() / per_point, 0.05 * 4 * half.x() * half.y() / per_point)
      << "nothing hides the base";
  // And the inside test agrees with the rays: just below where a ray from
  // above meets the top is inside, just above is not (off the grid's
  // lines, where MuJoCo's rays can slip between two triangles).
  for (double x = -1.43; x <= 1.4; x += 0.1) {
    for (double y = -0.93; y <= 0.9; y += 0.1) {
      const Eigen::Vector3d above = world_point({x, y, 1.0});
      const Eigen::Vector3d down = -(rotation * Eigen::Vector3d::UnitZ());
      const auto hit = world.ray(above, down);
      ASSERT_TRUE(hit.has_value());
      const Eigen::Vector3d surface = above + *hit * down;
      EXPECT_TRUE(inside_any_geom(world, surface + 1e-4 * down)) << x << " " << y;
      EXPECT_FALSE(inside_any_geom(world, surface - 1e-4 * down)) << x << " " << y;
    }
  }
}

TEST(GroundTruth, AFlushFaceOfTwoGeomsSideBySideStays) {
  MujocoWorld world(world_file("gt_flush.xml",
                               "<geom type=\"box\" size=\"0.5 1 0.5\" pos=\"-0.5 0 0\"/>"
                               "<geom type=\"box\" size=\"0.5 1 0.5\" pos=\"0.5 0 0\"/>"));
  const auto truth = sample_ground_truth(world, kAroundOrigin, {0.05, 0.05}, 5);
  const auto top = std::count_if(truth.surface_points.begin(), truth.surface_points.end(),
                                 [](const Eigen::Vector3d& p) { return p.z() > 0.5 - 1e-9; });
  EXPECT_NEAR(top, 4.0 / 0.0025, 0.1 * 4.0 / 0.0025);
  for (const auto& p : truth.surface_points) {
    EXPECT_GT(std::abs(p.x()), 1e-9) << "the faces pressed together at x = 0 cannot be seen";
  }
}

}  // namespace
}  // namespace ipp::sim
