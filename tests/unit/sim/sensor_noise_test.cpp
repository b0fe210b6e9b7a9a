#include "sim_backend/sensor_noise.h"

#include <gtest/gtest.h>

#include <numbers>

#include <cmath>

namespace ipp::sim {
namespace {

TEST(DepthNoise, MeanAndSpreadGrowWithTheSquareOfDepth) {
  for (const float z : {1.0f, 3.0f, 5.0f}) {
    std::vector<float> depth(200000, z);
    DepthNoise(0.0024, 1).apply(depth);
    double sum = 0.0;
    double squares = 0.0;
    for (const float d : depth) {
      sum += d - z;
      squares += (d - z) * (d - z);
    }
    const double mean = sum / depth.size();
    const double sigma = std::sqrt(squares / depth.size() - mean * mean);
    const double expected = 0.0024 * z * z;
    EXPECT_NEAR(mean, expected, 0.02 * expected + 1e-5) << z;
    EXPECT_NEAR(sigma, expected, 0.02 * expected + 1e-5) << z;
  }
}

TEST(DepthNoise, MissingReturnsStayAndSeedsRepeat) {
  std::vector<float> a = {INFINITY, NAN, 2.0f, 0.0f};
  std::vector<float> b = a;
  DepthNoise(0.0024, 7).apply(a);
  DepthNoise(0.0024, 7).apply(b);
  EXPECT_TRUE(std::isinf(a[0]));
  EXPECT_TRUE(std::isnan(a[1]));
  EXPECT_EQ(a[3], 0.0f);
  EXPECT_EQ(a[2], b[2]);
  EXPECT_NE(a[2], 2.0f);
}

TEST(PoseNoise, StaysWithinItsBoundsAndMoves) {
  PoseNoiseLimits limits;
  PoseNoise noise(limits, 3);
  // A vehicle heading north-east, where errors about the world's axes and
  // about its own differ.
  Eigen::Isometry3d truth = Eigen::Isometry3d::Identity();
  truth.translate(Eigen::Vector3d(1, 2, 1.5));
  truth.rotate(Eigen::AngleAxisd(std::numbers::pi / 4, Eigen::Vector3d::UnitZ()));
  double largest_position = 0.0;
  double largest_yaw = 0.0;
  for (int i = 0; i < 20000; ++i) {
    const Eigen::Isometry3d noisy = noise.apply(truth);
    EXPECT_LE(noise.position_offset().norm(), limits.position_m + 1e-12);
    EXPECT_LE(std::abs(noise.angle_offsets().x()), limits.roll_pitch_rad + 1e-12);
    EXPECT_LE(std::abs(noise.angle_offsets().y()), limits.roll_pitch_rad + 1e-12);
    EXPECT_LE(std::abs(noise.angle_offsets().z()), limits.yaw_rad + 1e-12);
    EXPECT_NEAR((noisy.translation() - truth.translation()).norm(), noise.position_offset().norm(),
                1e-12);
    // The orientation turned by the offsets about the vehicle's own axes:
    // seen from the vehicle, its roll, pitch and yaw errors are the offsets,
    // each within its bound.
    const Eigen::Vector3d angles = noise.angle_offsets();
    const Eigen::Matrix3d error = truth.linear().transpose() * noisy.linear();
    const Eigen::Matrix3d turned = (Eigen::AngleAxisd(angles.z(), Eigen::Vector3d::UnitZ()) *
                                    Eigen::AngleAxisd(angles.y(), Eigen::Vector3d::UnitY()) *
                                    Eigen::AngleAxisd(angles.x(), Eigen::Vector3d::UnitX()))
                                       .toRotationMatrix();
    EXPECT_TRUE(error.isApprox(turned, 1e-12));
    // The body's x axis tilts out of the horizontal by the pitch alone, and
    // its y axis by the roll (small angles), whatever the heading.
    const Eigen::Vector3d forward = noisy.linear().col(0);
    const Eigen::Vector3d left = noisy.linear().col(1);
    EXPECT_LE(std::abs(std::asin(forward.z())), limits.roll_pitch_rad + 1e-9);
    EXPECT_LE(std::abs(std::asin(left.z())), limits.roll_pitch_rad + 1e-6);
    largest_position = std::max(largest_position, noise.position_offset().norm());
    largest_yaw = std::max(largest_yaw, std::abs(noise.angle_offsets().z()));
  }
  EXPECT_GT(largest_position, 0.5 * limits.position_m) << "the walk explores its range";
  EXPECT_GT(largest_yaw, 0.5 * limits.yaw_rad);
}

TEST(PoseNoise, TheSameSeedWalksTheSameWayAndAnotherDoesNot) {
  const PoseNoiseLimits limits;
  PoseNoise a(limits, 5);
  PoseNoise b(limits, 5);
  PoseNoise other(limits, 6);
  const Eigen::Isometry3d truth(Eigen::Translation3d(1, 2, 3));
  bool differs = false;
  for (int i = 0; i < 100; ++i) {
    const Eigen::Isometry3d pa = a.apply(truth);
    const Eigen::Isometry3d pb = b.apply(truth);
    const Eigen::Isometry3d po = other.apply(truth);
    EXPECT_EQ(pa.matrix(), pb.matrix()) << "step " << i;
    differs = differs || !pa.isApprox(po);
  }
  EXPECT_TRUE(differs);
}

}  // namespace
}  // namespace ipp::sim
