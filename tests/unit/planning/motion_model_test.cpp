#include "planning/motion_model.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

namespace ipp::planning {
namespace {

TEST(MotionModel, TranslationTimeIsTheAnalyticTrapezoid) {
  const MotionModel model(PlannerConfig{});                                // 1 m/s, 1 m/s^2
  EXPECT_NEAR(model.translation_time(3.0), 3.0 / 1.0 + 1.0 / 1.0, 1e-12);  // cruise phase
  EXPECT_NEAR(model.translation_time(1.0), 2.0, 1e-12);                    // just reaches v_max
  EXPECT_NEAR(model.translation_time(0.5), 2.0 * std::sqrt(0.5), 1e-12);   // triangle
  EXPECT_EQ(model.translation_time(0.0), 0.0);
  PlannerConfig fast;
  fast.max_velocity_mps = 2.0;
  fast.max_acceleration_mps2 = 0.5;
  EXPECT_NEAR(MotionModel(fast).translation_time(10.0), 10.0 / 2.0 + 2.0 / 0.5, 1e-12);
}

TEST(MotionModel, YawTurnsInParallelTheShortWayRound) {
  const MotionModel model(PlannerConfig{});  // pi/2 rad/s
  const Pose4 a{{0, 0, 0}, 0.0};
  EXPECT_NEAR(model.execution_time(a, {{3, 0, 0}, std::numbers::pi / 2}), 4.0, 1e-12);
  EXPECT_NEAR(model.execution_time(a, {{0.1, 0, 0}, std::numbers::pi}), 2.0, 1e-12);
  EXPECT_NEAR(model.yaw_time(3.0, -3.0), (2 * std::numbers::pi - 6.0) / (std::numbers::pi / 2),
              1e-12);
}

TEST(MotionModel, SamplesStayWithinTheLimitsAndEndAtTheGoal) {
  const PlannerConfig config;
  const MotionModel model(config);
  for (const auto& [to, yaw] : std::vector<std::pair<Eigen::Vector3d, double>>{
           {{1.5, 0.0, 0.0}, 0.0}, {{0.3, -0.4, 0.2}, 2.5}, {{0.0, 0.0, 0.0}, -1.0}}) {
    const Pose4 from{{1, 2, 1}, 0.5};
    const Pose4 goal{from.position + to, yaw};
    const auto samples = model.sample(from, goal, 0.05);
    ASSERT_GE(samples.size(), 2u);
    EXPECT_NEAR(samples.front().time_s, 0.0, 1e-12);
    EXPECT_NEAR(samples.back().time_s, model.execution_time(from, goal), 1e-9);
    EXPECT_NEAR((samples.back().position - goal.position).norm(), 0.0, 1e-9);
    EXPECT_NEAR(yaw_difference(samples.back().yaw, goal.yaw), 0.0, 1e-9);
    for (std::size_t i = 1; i < samples.size(); ++i) {
      const double dt = samples[i].time_s - samples[i - 1].time_s;
      EXPECT_LE(samples[i].velocity.norm(), config.max_velocity_mps + 1e-9);
      EXPECT_LE(std::abs(samples[i].yaw_rate), config.max_yaw_rate_radps + 1e-9);
      if (dt > 1e-9) {
        const double acceleration = (samples[i].velocity - samples[i - 1].velocity).norm() / dt;
        EXPECT_LE(acceleration, config.max_acceleration_mps2 * 1.05 + 1e-6);
        EXPECT_LE((samples[i].position - samples[i - 1].position).norm() / dt,
                  config.max_velocity_mps + 1e-6);
        // The yaw itself turns no faster than the rate allows, not only the
        // rate reported.
        EXPECT_LE(std::abs(yaw_difference(samples[i].yaw, samples[i - 1].yaw)) / dt,
                  config.max_yaw_rate_radps + 1e-6);
      }
    }
  }
}

}  // namespace
}  // namespace ipp::planning
