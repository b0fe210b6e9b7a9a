#include "trajectory_follower.h"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace ipp::sim {
namespace {

// How close counts as having arrived at the end of a segment.
constexpr double kArrivalTolerance_m = 0.01;
constexpr double kArrivalToleranceYaw_rad = 0.01;
// How fast a tracking error is closed (1 / time constant).
constexpr double kClosingGain_per_s = 2.0;

Eigen::Vector3d clamp_norm(const Eigen::Vector3d& v, double max_norm) {
  const double norm = v.norm();
  return norm > max_norm ? Eigen::Vector3d(v * (max_norm / norm)) : v;
}

}  // namespace

double wrap_angle(double angle_rad) {
  const double two_pi = 2.0 * std::numbers::pi;
  double wrapped = std::fmod(angle_rad + std::numbers::pi, two_pi);
  if (wrapped <= 0.0) wrapped += two_pi;
  return wrapped - std::numbers::pi;
}

TrajectoryFollower::TrajectoryFollower(const DynamicLimits& limits, const Eigen::Vector3d& position,
                                       double yaw_rad)
    : limits_(limits), position_(position), yaw_(yaw_rad) {}

void TrajectoryFollower::follow(std::vector<ReferencePoint> reference) {
  reference_ = std::move(reference);
  clock_s_ = 0.0;
}

ReferencePoint TrajectoryFollower::reference_at(double time_s) const {
  if (reference_.empty()) return {time_s, position_, yaw_, Eigen::Vector3d::Zero()};
  const auto after =
      std::upper_bound(reference_.begin(), reference_.end(), time_s,
                       [](double t, const ReferencePoint& point) { return t < point.time_s; });
  if (after == reference_.begin()) return reference_.front();
  if (after == reference_.end()) {
    ReferencePoint last = reference_.back();
    last.velocity.setZero();
    return last;
  }
  const auto& a = *(after - 1);
  const auto& b = *after;
  const double span = b.time_s - a.time_s;
  const double s = span > 0.0 ? (time_s - a.time_s) / span : 1.0;
  // Cubic Hermite: exact for the planner's piecewise-quadratic profiles.
  const double s2 = s * s;
  const double s3 = s2 * s;
  const Eigen::Vector3d position = (2 * s3 - 3 * s2 + 1) * a.position +
                                   (s3 - 2 * s2 + s) * span * a.velocity +
                                   (-2 * s3 + 3 * s2) * b.position + (s3 - s2) * span * b.velocity;
  const Eigen::Vector3d velocity =
      span > 0.0 ? Eigen::Vector3d(
                       ((6 * s2 - 6 * s) * a.position + (3 * s2 - 4 * s + 1) * span * a.velocity +
                        (-6 * s2 + 6 * s) * b.position + (3 * s2 - 2 * s) * span * b.velocity) /
                       span)
                 : b.velocity;
  return {time_s, position, a.yaw_rad + s * wrap_angle(b.yaw_rad - a.yaw_rad), velocity};
}

void TrajectoryFollower::step(double dt_s) {
  const ReferencePoint now = reference_at(clock_s_);
  clock_s_ += dt_s;
  const ReferencePoint next = reference_at(clock_s_);
  // Feed forward the reference's own velocity and close the remaining gap
  // proportionally, no faster than the vehicle could brake over it; then
  // respect the limits.
  const Eigen::Vector3d error = now.position - position_;
  const double gap = error.norm();
  Eigen::Vector3d wanted = (next.position - now.position) / dt_s;
  if (gap > 0.0) {
    const double closing = std::min({kClosingGain_per_s * gap, gap / dt_s,
                                     std::sqrt(2.0 * limits_.max_acceleration_mps2 * gap)});
    wanted += error / gap * closing;
  }
  const Eigen::Vector3d change =
      clamp_norm(wanted - velocity_, limits_.max_acceleration_mps2 * dt_s);
  velocity_ = clamp_norm(velocity_ + change, limits_.max_velocity_mps);
  position_ += velocity_ * dt_s;
  const double max_turn = limits_.max_yaw_rate_radps * dt_s;
  yaw_ = wrap_angle(yaw_ + std::clamp(wrap_angle(next.yaw_rad - yaw_), -max_turn, max_turn));
}

bool TrajectoryFollower::done() const {
  if (reference_.empty()) return true;
  const auto& last = reference_.back();
  return clock_s_ >= last.time_s && (last.position - position_).norm() < kArrivalTolerance_m &&
         std::abs(wrap_angle(last.yaw_rad - yaw_)) < kArrivalToleranceYaw_rad;
}

double TrajectoryFollower::tracking_error_m() const {
  return (reference_at(clock_s_).position - position_).norm();
}

}  // namespace ipp::sim
