#include "sim_backend/trajectory_follower.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

namespace ipp::sim {
namespace {

// A straight move of `length` along x under a trapezoid profile (the
// planner's motion model), sampled every `period`.
std::vector<ReferencePoint> trapezoid(double length, double v_max, double a_max, double period,
                                      double yaw = 0.0) {
  const double t_ramp = std::min(v_max / a_max, std::sqrt(length / a_max));
  const double v_top = a_max * t_ramp;
  const double d_ramp = 0.5 * a_max * t_ramp * t_ramp;
  const double t_cruise = (length - 2.0 * d_ramp) / v_top;
  const double total = 2.0 * t_ramp + t_cruise;
  std::vector<ReferencePoint> points;
  for (double t = 0.0;; t += period) {
    const double s = std::min(t, total);
    double x = 0.0;
    double v = 0.0;
    if (s < t_ramp) {
      x = 0.5 * a_max * s * s;
      v = a_max * s;
    } else if (s < t_ramp + t_cruise) {
      x = d_ramp + v_top * (s - t_ramp);
      v = v_top;
    } else {
      const double r = total - s;
      x = length - 0.5 * a_max * r * r;
      v = a_max * r;
    }
    points.push_back({s, Eigen::Vector3d(x, 0, 1), yaw, Eigen::Vector3d(v, 0, 0)});
    if (t >= total) break;
  }
  return points;
}

TEST(TrajectoryFollower, TracksAFeasibleReferenceClosely) {
  TrajectoryFollower follower({1.0, 1.0, std::numbers::pi / 2}, {0, 0, 1}, 0.0);
  follower.follow(trapezoid(4.0, 1.0, 1.0, 0.1));
  double worst = 0.0;
  int steps = 0;
  while (!follower.done() && steps < 1000) {
    follower.step(0.05);
    worst = std::max(worst, follower.tracking_error_m());
    ++steps;
  }
  EXPECT_TRUE(follower.done());
  EXPECT_LT(worst, 0.02);
  EXPECT_NEAR(follower.position().x(), 4.0, 0.01);
  EXPECT_LT(steps * 0.05, 5.0 + 0.5) << "arrives about when the reference does";
}

TEST(TrajectoryFollower, NeverExceedsItsLimitsOnAnImpossibleReference) {
  const DynamicLimits limits{1.0, 1.0, std::numbers::pi / 2};
  TrajectoryFollower follower(limits, {0, 0, 1}, 0.0);
  // Jump 3 m and half a turn at once.
  follower.follow({{0.0, {0, 0, 1}, 0.0, {0, 0, 0}}, {0.1, {3, 0, 1}, 3.0, {0, 0, 0}}});
  const double dt = 0.05;
  Eigen::Vector3d velocity = follower.velocity();
  double yaw = follower.yaw_rad();
  for (int i = 0; i < 200 && !follower.done(); ++i) {
    follower.step(dt);
    EXPECT_LE(follower.velocity().norm(), limits.max_velocity_mps + 1e-9);
    EXPECT_LE((follower.velocity() - velocity).norm() / dt, limits.max_acceleration_mps2 + 1e-9);
    EXPECT_LE(std::abs(wrap_angle(follower.yaw_rad() - yaw)) / dt,
              limits.max_yaw_rate_radps + 1e-9);
    velocity = follower.velocity();
    yaw = follower.yaw_rad();
  }
  EXPECT_TRUE(follower.done());
  EXPECT_NEAR(follower.position().x(), 3.0, 0.01);
  EXPECT_NEAR(follower.yaw_rad(), 3.0, 0.01);
}

TEST(TrajectoryFollower, TurnsTheShortWayAcrossTheBackOfTheCircle) {
  // From 3.0 rad to -3.0 rad: 0.28 rad through pi, not 6 rad through 0,
  // both in the reference between its samples and in the turn.
  TrajectoryFollower follower({1.0, 1.0, std::numbers::pi / 2}, {0, 0, 1}, 3.0);
  follower.follow({{0.0, Eigen::Vector3d(0, 0, 1), 3.0, Eigen::Vector3d::Zero()},
                   {1.0, Eigen::Vector3d(0, 0, 1), -3.0, Eigen::Vector3d::Zero()}});
  int steps = 0;
  while (!follower.done() && steps < 100) {
    follower.step(0.05);
    EXPECT_GT(std::abs(follower.yaw_rad()), 2.95) << "turning through 0 at step " << steps;
    ++steps;
  }
  EXPECT_TRUE(follower.done());
  EXPECT_NEAR(follower.yaw_rad(), -3.0, 0.01);
}

TEST(TrajectoryFollower, AnEmptyReferenceIsDoneAtOnce) {
  TrajectoryFollower follower({}, {1, 2, 3}, 0.5);
  follower.follow({});
  EXPECT_TRUE(follower.done());
  follower.step(0.05);
  EXPECT_EQ(follower.position(), Eigen::Vector3d(1, 2, 3));
}

TEST(WrapAngle, MapsIntoTheHalfOpenCircle) {
  EXPECT_NEAR(wrap_angle(3 * std::numbers::pi), std::numbers::pi, 1e-12);
  EXPECT_NEAR(wrap_angle(-std::numbers::pi), std::numbers::pi, 1e-12);
  EXPECT_NEAR(wrap_angle(0.5 + 4 * std::numbers::pi), 0.5, 1e-12);
}

}  // namespace
}  // namespace ipp::sim
