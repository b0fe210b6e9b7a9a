#include "sim_backend/depth_camera.h"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>

namespace ipp::sim {
namespace {

// `before` goes ahead of the assets (<compiler>, <option>).
std::string write_world(const std::string& name, const std::string& worldbody,
                        const std::string& before = "") {
  const std::string path = ::testing::TempDir() + "/" + name;
  std::ofstream(path)
      << "<mujoco model=\"" << name << "\">\n"
      << before << "<asset><mesh name=\"wedge\" vertex=\"0 0 0  1 0 0  0 1 0  0 0 1\"/></asset>\n"
      << "<worldbody>\n"
      << worldbody << "</worldbody>\n</mujoco>\n";
  return path;
}

const char* kBoxes =
    "<geom type=\"plane\" size=\"20 20 0.1\"/>\n"
    "<geom type=\"box\" pos=\"3 0 1\" size=\"0.5 2 1\"/>\n"
    "<geom type=\"box\" pos=\"1.5 -1.5 0.5\" size=\"0.3 0.3 0.5\" euler=\"0 0 30\"/>\n"
    "<geom type=\"box\" pos=\"-2 2 1\" size=\"1 0.2 1\"/>\n";

const char* kEveryGeomType =
    "<geom type=\"plane\" size=\"20 20 0.1\"/>\n"
    "<geom type=\"box\" pos=\"3 0 1\" size=\"0.5 2 1\"/>\n"
    "<geom type=\"sphere\" pos=\"2 2 1\" size=\"0.5\"/>\n"
    "<geom type=\"cylinder\" pos=\"2 -2 1\" size=\"0.4 1\"/>\n"
    "<geom type=\"capsule\" pos=\"-2 2 1\" size=\"0.3 0.6\"/>\n"
    "<geom type=\"ellipsoid\" pos=\"-2 -2 1\" size=\"0.6 0.3 0.4\"/>\n"
    "<geom type=\"mesh\" mesh=\"wedge\" pos=\"0 3 0.5\"/>\n";

// Fraction of pixels on a grid whose rendered depth agrees with mj_ray
// through the pixel centre within `tolerance`; counts compared pixels.
double agreement(MujocoWorld& world, DepthCamera& camera, const Eigen::Vector3d& position,
                 double yaw, double tolerance, int* compared) {
  const Eigen::Quaterniond orientation(Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()));
  world.set_vehicle_pose(position, orientation);
  const auto depth = camera.render();
  const auto& spec = camera.spec();
  const double f = camera.focal_length_px();
  int agree = 0;
  *compared = 0;
  for (int v = 4; v < spec.height; v += 9) {
    for (int u = 4; u < spec.width; u += 9) {
      const float rendered = depth[static_cast<std::size_t>(v) * spec.width + u];
      // Optical frame (x right, y down, z forward) to body (x forward, z up).
      const Eigen::Vector3d optical((u + 0.5 - spec.width / 2.0) / f,
                                    (v + 0.5 - spec.height / 2.0) / f, 1.0);
      const Eigen::Vector3d body(optical.z(), -optical.x(), -optical.y());
      const auto hit = world.ray(position, (orientation * body).normalized());
      const double planar = hit ? *hit / optical.norm() : INFINITY;
      if (!std::isfinite(rendered) && !(planar <= spec.max_range_m)) continue;
      ++*compared;
      agree += std::abs(rendered - planar) <= tolerance;
    }
  }
  return static_cast<double>(agree) / std::max(*compared, 1);
}

TEST(DepthCamera, RenderedDepthAgreesWithRayCastingToAMillimetre) {
  MujocoWorld world(write_world("boxes.xml", kBoxes));
  DepthCamera camera(world, {320, 240, 5.0});
  for (const auto& [position, yaw] : std::vector<std::pair<Eigen::Vector3d, double>>{
           {{0, 0, 1}, 0.0}, {{0, 0, 1.5}, 2.3}, {{0.5, -0.5, 0.8}, -0.7}}) {
    int compared = 0;
    EXPECT_GE(agreement(world, camera, position, yaw, 1e-3, &compared), 0.99)
        << position.transpose() << " yaw " << yaw;
    EXPECT_GT(compared, 200);
  }
}

TEST(DepthCamera, EveryGeomTypeLoadsAndRenders) {
  MujocoWorld world(write_world("every_geom.xml", kEveryGeomType));
  EXPECT_EQ(world.model()->ngeom, 7 + 1) << "the seven of the world and the MAV's sphere";
  DepthCamera camera(world, {160, 120, 5.0});
  for (const double yaw : {0.0, 1.57, 3.14, -1.57}) {
    int compared = 0;
    // Curved geoms are drawn tessellated: a centimetre.
    EXPECT_GE(agreement(world, camera, {0, 0, 1}, yaw, 0.01, &compared), 0.97) << yaw;
  }
}

TEST(DepthCamera, NothingInRangeIsInfinite) {
  MujocoWorld world(write_world("far.xml", "<geom type=\"box\" pos=\"20 0 0\" size=\"1 1 1\"/>\n"));
  DepthCamera camera(world, {64, 48, 5.0});
  world.set_vehicle_pose({0, 0, 0}, Eigen::Quaterniond::Identity());
  for (const float d : camera.render()) EXPECT_TRUE(std::isinf(d));
  EXPECT_NEAR(camera.focal_length_px(), 24.0 / std::tan(73.7 / 2 * M_PI / 180), 1e-9);
}

// MuJoCo draws a skybox as a cylinder at 0.7 of the far clip, writing
// depth: a camera wide enough would see it within its range, a wall that is
// not there.
TEST(DepthCamera, ASkyboxIsNoSurfaceHoweverWideTheCamera) {
  MujocoWorld world(
      write_world("sky.xml", "<geom type=\"box\" pos=\"20 0 0\" size=\"1 1 1\"/>\n",
                  "<asset><texture type=\"skybox\" builtin=\"gradient\" rgb1=\".3 .5 .7\" "
                  "rgb2=\"0 0 0\" width=\"64\" height=\"64\"/></asset>\n"),
      {.collision_radius_m = 1.2, .vertical_fov_deg = 150.0});
  DepthCamera camera(world, {64, 48, 5.0});
  world.set_vehicle_pose({0, 0, 0}, Eigen::Quaterniond::Identity());
  for (const float d : camera.render()) EXPECT_TRUE(std::isinf(d)) << d;
}

// The depth at the middle of the image, from the origin looking along x.
float centre_depth(MujocoWorld& world) {
  DepthCamera camera(world, {64, 48, 5.0});
  world.set_vehicle_pose({0, 0, 1}, Eigen::Quaterniond::Identity());
  return camera.render()[24 * 64 + 32];
}

TEST(DepthCamera, TheCameraLooksAlongTheBodyWhateverTheFilesAngleConventions) {
  MujocoWorld world(
      write_world("radian.xml", kBoxes, "<compiler angle=\"radian\" eulerseq=\"zyx\"/>\n"));
  EXPECT_NEAR(centre_depth(world), 2.5, 0.01);  // the face of the box at x = 3
  DepthCamera camera(world, {160, 120, 5.0});
  int compared = 0;
  EXPECT_GE(agreement(world, camera, {0.5, -0.5, 0.8}, -0.7, 1e-3, &compared), 0.99);
}

TEST(DepthCamera, GeomsOfEveryGroupButTheVehiclesAreSeenAndSitesAreNot) {
  MujocoWorld world(write_world("groups.xml",
                                "<geom type=\"box\" pos=\"3 0 1\" size=\"0.5 2 1\" group=\"3\"/>\n"
                                "<site pos=\"1 0 1\" size=\"0.3\"/>\n"));
  EXPECT_NEAR(centre_depth(world), 2.5, 0.01);
}

// A small vehicle comes closer to a wall than the default near plane: the
// wall is seen, not clipped away and looked through.
TEST(DepthCamera, ASmallVehicleSeesTheWallItCanComeClosestTo) {
  MujocoWorld world(
      write_world("close.xml", "<geom type=\"box\" pos=\"0.53 0 1\" size=\"0.5 2 1\"/>\n"),
      {.collision_radius_m = 0.02});
  EXPECT_NEAR(centre_depth(world), 0.03, 1e-3);
  EXPECT_FALSE(world.in_collision()) << "the vehicle may come that close";
}

// MuJoCo draws a spatial tendon as capsules: it neither collides nor is
// ground truth, so it may not be measured.
TEST(DepthCamera, TendonsAreNotSurfaces) {
  MujocoWorld world(write_world(
      "tendon.xml",
      "<site name=\"left\" pos=\"2 1 1\"/>\n"
      "<site name=\"right\" pos=\"2 -1 1\"/>\n",
      "<tendon><spatial width=\"0.1\"><site site=\"left\"/><site site=\"right\"/></spatial>"
      "</tendon>\n"));
  DepthCamera camera(world, {64, 48, 5.0});
  world.set_vehicle_pose({0, 0, 1}, Eigen::Quaterniond::Identity());
  int measured = 0;
  for (const float d : camera.render()) measured += std::isfinite(d);
  EXPECT_EQ(measured, 0) << "pixels that saw the tendon";
}

TEST(MujocoWorld, BadFilesAreReportedNotFatal) {
  EXPECT_THROW(MujocoWorld("/nonexistent/world.xml"), std::runtime_error);
  const std::string broken = ::testing::TempDir() + "/broken.xml";
  std::ofstream(broken) << "<mujoco><worldbody><geom type=\"box\"/></worldbody></mujoco>";
  EXPECT_THROW(MujocoWorld{broken}, std::runtime_error);
  const std::string not_mjcf = ::testing::TempDir() + "/not_mjcf.xml";
  std::ofstream(not_mjcf) << "hello";
  EXPECT_THROW(MujocoWorld{not_mjcf}, std::runtime_error);
  try {
    MujocoWorld world(write_world(
        "group5.xml", "<geom name=\"wall\" type=\"box\" size=\"1 1 1\" group=\"5\"/>\n"));
    ADD_FAILURE() << "a geom in the vehicle's group loaded";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("geom wall is in group 5"), std::string::npos) << e.what();
  }
  // MuJoCo renders a group past 5 as 5: hidden from the camera too.
  try {
    MujocoWorld world(write_world(
        "group7.xml", "<geom name=\"pillar\" type=\"box\" size=\"1 1 1\" group=\"7\"/>\n"));
    ADD_FAILURE() << "a geom in a group the camera cannot see loaded";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("geom pillar is in group 7"), std::string::npos)
        << e.what();
  }
  // Nor does it draw a transparent geom into the depth buffer: by its own
  // colour, or its material's when its own is the default.
  const char* glass = "<asset><material name=\"glass\" rgba=\"1 1 1 0.3\"/></asset>\n";
  for (const char* geom :
       {"<geom name=\"proxy\" type=\"box\" size=\"1 1 1\" rgba=\"1 0 0 0\"/>\n",
        "<geom name=\"proxy\" type=\"box\" size=\"1 1 1\" rgba=\"1 0 0 0.5\"/>\n",
        "<geom name=\"proxy\" type=\"box\" size=\"1 1 1\" material=\"glass\"/>\n"}) {
    SCOPED_TRACE(geom);
    try {
      MujocoWorld world(write_world("transparent.xml", geom, glass));
      ADD_FAILURE() << "a geom the camera cannot see loaded";
    } catch (const std::runtime_error& e) {
      EXPECT_NE(std::string(e.what()).find("geom proxy is transparent"), std::string::npos)
          << e.what();
    }
  }
  // A colour of its own is drawn over the material's.
  EXPECT_NO_THROW(MujocoWorld(write_world(
      "tinted.xml", "<geom type=\"box\" size=\"1 1 1\" material=\"glass\" rgba=\"1 0 0 1\"/>\n",
      glass)));
}

}  // namespace
}  // namespace ipp::sim

namespace ipp::sim {
namespace {

TEST(MujocoWorld, TheCollisionSphereTouchingAGeomIsACollision) {
  MujocoWorld world(write_world("collide.xml", kEveryGeomType), {.collision_radius_m = 0.5});
  world.set_vehicle_pose({0, 0, 1.5}, Eigen::Quaterniond::Identity());
  EXPECT_FALSE(world.in_collision());
  world.set_vehicle_pose({2.1, 0, 1.0}, Eigen::Quaterniond::Identity());  // box face at x = 2.5
  Eigen::Vector3d where;
  EXPECT_TRUE(world.in_collision(&where));
  EXPECT_NEAR(where.x(), 2.5, 0.2);
  world.set_vehicle_pose({0, 0, 0.4}, Eigen::Quaterniond::Identity());  // the floor
  EXPECT_TRUE(world.in_collision());
  world.set_vehicle_pose({1.9, 0, 1.0}, Eigen::Quaterniond::Identity());  // 0.1 m clear
  EXPECT_FALSE(world.in_collision());
}

TEST(MujocoWorld, GeomsTheFileKeepsOutOfContactsAreObstaclesAllTheSame) {
  MujocoWorld world(
      write_world(
          "no_contacts.xml",
          "<geom type=\"box\" pos=\"3 0 1\" size=\"0.5 2 1\" contype=\"0\" conaffinity=\"0\"/>\n"
          "<geom type=\"box\" pos=\"-3 0 1\" size=\"0.5 2 1\" contype=\"2\" conaffinity=\"2\"/>\n",
          "<option><flag contact=\"disable\"/></option>\n"),
      {.collision_radius_m = 0.5});
  world.set_vehicle_pose({0, 0, 1}, Eigen::Quaterniond::Identity());
  EXPECT_FALSE(world.in_collision());
  world.set_vehicle_pose({2.1, 0, 1}, Eigen::Quaterniond::Identity());
  EXPECT_TRUE(world.in_collision());
  world.set_vehicle_pose({-2.1, 0, 1}, Eigen::Quaterniond::Identity());
  EXPECT_TRUE(world.in_collision());
}

TEST(MujocoWorld, AWorldThatGivesGeomsNoMassTakesTheVehicleAllTheSame) {
  for (const char* compiler :
       {"<compiler inertiafromgeom=\"false\"/>\n", "<default><geom density=\"0\"/></default>\n",
        "<compiler inertiafromgeom=\"true\"/><default><geom density=\"0\"/></default>\n"}) {
    SCOPED_TRACE(compiler);
    MujocoWorld world(
        write_world("massless.xml", "<geom type=\"box\" pos=\"3 0 1\" size=\"0.5 2 1\"/>\n",
                    compiler),
        {.collision_radius_m = 0.5});
    world.set_vehicle_pose({2.1, 0, 1}, Eigen::Quaterniond::Identity());
    EXPECT_TRUE(world.in_collision());
  }
}

TEST(MujocoWorld, OptionsThatWouldSkipCollisionDetectionLeaveItOn) {
  // Each keeps MuJoCo from looking for contacts, or for the vehicle's: the
  // constraint solver off, predefined pairs only (none name the vehicle),
  // no room for a contact.
  for (const char* option : {"<option><flag constraint=\"disable\"/></option>\n",
                             "<option collision=\"predefined\"/>\n", "<size nconmax=\"0\"/>\n"}) {
    SCOPED_TRACE(option);
    MujocoWorld world(write_world("skipped_contacts.xml",
                                  "<geom type=\"box\" pos=\"3 0 1\" size=\"0.5 2 1\"/>\n", option),
                      {.collision_radius_m = 0.5});
    world.set_vehicle_pose({0, 0, 1}, Eigen::Quaterniond::Identity());
    EXPECT_FALSE(world.in_collision());
    world.set_vehicle_pose({2.1, 0, 1}, Eigen::Quaterniond::Identity());
    EXPECT_TRUE(world.in_collision());
  }
}

}  // namespace
}  // namespace ipp::sim
