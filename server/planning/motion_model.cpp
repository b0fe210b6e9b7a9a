#include "motion_model.h"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace ipp::planning {

double yaw_difference(double from, double to) {
  double d = std::fmod(to - from, 2.0 * std::numbers::pi);
  if (d <= -std::numbers::pi) d += 2.0 * std::numbers::pi;
  if (d > std::numbers::pi) d -= 2.0 * std::numbers::pi;
  return d;
}

MotionModel::MotionModel(const PlannerConfig& config)
    : v_max_(config.max_velocity_mps),
      a_max_(config.max_acceleration_mps2),
      yaw_rate_(config.max_yaw_rate_radps) {}

double MotionModel::translation_time(double distance_m) const {
  const double ramp = v_max_ * v_max_ / a_max_;  // distance to speed up and slow down
  if (distance_m >= ramp) return distance_m / v_max_ + v_max_ / a_max_;
  return 2.0 * std::sqrt(distance_m / a_max_);
}

double MotionModel::yaw_time(double from_yaw, double to_yaw) const {
  return std::abs(yaw_difference(from_yaw, to_yaw)) / yaw_rate_;
}

double MotionModel::execution_time(const Pose4& from, const Pose4& to) const {
  return std::max(translation_time((to.position - from.position).norm()),
                  yaw_time(from.yaw, to.yaw));
}

double MotionModel::travelled(double distance, double t, double total, double* speed) const {
  // Stretching the profile in time by k lowers speed by k and acceleration
  // by k^2, so it stays within the limits.
  const double natural = translation_time(distance);
  if (natural <= 0.0 || distance <= 0.0) {
    *speed = 0.0;
    return 0.0;
  }
  const double k = total / natural;
  const double tau = std::clamp(t / k, 0.0, natural);
  const double peak = std::min(v_max_, std::sqrt(distance * a_max_));
  const double ramp_time = peak / a_max_;
  double s;
  double v;
  if (tau < ramp_time) {
    v = a_max_ * tau;
    s = 0.5 * a_max_ * tau * tau;
  } else if (tau <= natural - ramp_time) {
    v = peak;
    s = 0.5 * a_max_ * ramp_time * ramp_time + peak * (tau - ramp_time);
  } else {
    const double left = natural - tau;
    v = a_max_ * left;
    s = distance - 0.5 * a_max_ * left * left;
  }
  *speed = v / k;
  return std::clamp(s, 0.0, distance);
}

std::vector<TrajectorySample> MotionModel::sample(const Pose4& from, const Pose4& to,
                                                  double period_s) const {
  const Eigen::Vector3d delta = to.position - from.position;
  const double distance = delta.norm();
  const Eigen::Vector3d direction =
      distance > 0 ? Eigen::Vector3d(delta / distance) : Eigen::Vector3d::Zero();
  const double turn = yaw_difference(from.yaw, to.yaw);
  const double total = execution_time(from, to);
  std::vector<TrajectorySample> samples;
  const int steps = std::max(1, static_cast<int>(std::ceil(total / period_s - 1e-9)));
  for (int i = 0; i <= steps; ++i) {
    const double t = std::min(total, i * period_s);
    TrajectorySample sample;
    sample.time_s = t;
    double speed = 0.0;
    sample.position = from.position + direction * travelled(distance, t, total, &speed);
    sample.velocity = direction * speed;
    // Constant yaw rate over the whole segment: never above the limit.
    const double fraction = total > 0 ? t / total : 1.0;
    sample.yaw = from.yaw + turn * fraction;
    sample.yaw_rate = total > 0 && i < steps ? turn / total : 0.0;
    samples.push_back(sample);
  }
  if (total == 0.0) samples.resize(1);
  return samples;
}

}  // namespace ipp::planning
