#pragma once

#include <Eigen/Core>

#include <vector>

#include "planner_config.h"

namespace ipp::planning {

struct Pose4 {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  double yaw = 0.0;
};

struct TrajectorySample {
  double time_s = 0.0;
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  double yaw = 0.0;
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();
  double yaw_rate = 0.0;
};

// The vehicle's dynamics as the planner sees them: straight segments flown
// with a trapezoidal speed profile (v_max, a_max) while the yaw turns at most
// at the yaw-rate limit, both at once (DESIGN.md §5).
class MotionModel {
 public:
  explicit MotionModel(const PlannerConfig& config);

  // Time of the translation alone (trapezoid, or triangle when too short).
  double translation_time(double distance_m) const;
  double yaw_time(double from_yaw, double to_yaw) const;
  // Execution time of a segment: translation and yaw in parallel.
  double execution_time(const Pose4& from, const Pose4& to) const;

  // The segment sampled every `period_s` (and at its end), within the limits.
  std::vector<TrajectorySample> sample(const Pose4& from, const Pose4& to, double period_s) const;

 private:
  // Distance travelled after `t` seconds along a trapezoid of total time
  // `total` for `distance`, time-stretched when the yaw needs longer.
  double travelled(double distance, double t, double total, double* speed) const;

  double v_max_;
  double a_max_;
  double yaw_rate_;
};

// Shortest signed angle from `from` to `to`, in (-pi, pi].
double yaw_difference(double from, double to);

}  // namespace ipp::planning
