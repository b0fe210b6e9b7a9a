#include "planning/clearance_rule.h"

#include <gtest/gtest.h>

namespace ipp::planning {
namespace {

constexpr double kRadius = 1.2;
constexpr double kTolerance = 0.05;

TEST(ClearanceRule, OnceClearAPathMustStayClear) {
  ClearanceRule rule(kRadius, kTolerance);
  EXPECT_TRUE(rule.admits(2.0));
  EXPECT_TRUE(rule.admits(kRadius));
  EXPECT_DOUBLE_EQ(rule.floor(), kRadius);
  EXPECT_FALSE(rule.admits(kRadius - 0.01));
}

TEST(ClearanceRule, FromWithinTheRadiusAPathMayLeaveButNotApproach) {
  ClearanceRule rule(kRadius, kTolerance);
  EXPECT_TRUE(rule.admits(0.8));
  EXPECT_TRUE(rule.admits(0.9));
  EXPECT_TRUE(rule.admits(0.9 - kTolerance / 2));  // within the field's steps
  EXPECT_DOUBLE_EQ(rule.floor(), 0.9 - kTolerance);
  EXPECT_FALSE(rule.admits(0.8));
}

TEST(ClearanceRule, AfterLeavingTheRadiusAPathMayNotReturnIntoIt) {
  ClearanceRule rule(kRadius, kTolerance);
  EXPECT_TRUE(rule.admits(1.0));
  EXPECT_TRUE(rule.admits(1.3));
  EXPECT_FALSE(rule.admits(1.15));
}

TEST(ClearanceRule, NoPathEntersAnObstacle) {
  ClearanceRule rule(kRadius, kTolerance);
  EXPECT_FALSE(rule.admits(0.0));
  EXPECT_FALSE(rule.admits(-0.3));
  ClearanceRule point_vehicle(0.0, kTolerance);
  EXPECT_FALSE(point_vehicle.admits(0.0));
  EXPECT_TRUE(point_vehicle.admits(0.1));
}

}  // namespace
}  // namespace ipp::planning
