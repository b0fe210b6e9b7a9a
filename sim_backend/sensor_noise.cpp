#include "sensor_noise.h"

#include <algorithm>
#include <cmath>

#include "random_vector.h"

namespace ipp::sim {

void DepthNoise::apply(std::vector<float>& depth) {
  std::normal_distribution<double> standard;
  for (float& z : depth) {
    if (!std::isfinite(z) || z <= 0.0f) continue;
    const double scale = coefficient_ * static_cast<double>(z) * z;
    z = static_cast<float>(z + scale + scale * standard(rng_));
  }
}

Eigen::Isometry3d PoseNoise::apply(const Eigen::Isometry3d& truth) {
  std::normal_distribution<double> standard;
  // Position: a step, then back onto the sphere where it left it.
  position_ += limits_.step_fraction * limits_.position_m * random_vector(standard, rng_);
  if (position_.norm() > limits_.position_m) position_ *= limits_.position_m / position_.norm();
  const Eigen::Vector3d angle_limits(limits_.roll_pitch_rad, limits_.roll_pitch_rad,
                                     limits_.yaw_rad);
  for (int i = 0; i < 3; ++i) {
    angles_[i] += limits_.step_fraction * angle_limits[i] * standard(rng_);
    // Reflect at the bounds so the walk stays inside without sticking there.
    if (angles_[i] > angle_limits[i]) angles_[i] = 2 * angle_limits[i] - angles_[i];
    if (angles_[i] < -angle_limits[i]) angles_[i] = -2 * angle_limits[i] - angles_[i];
    angles_[i] = std::clamp(angles_[i], -angle_limits[i], angle_limits[i]);
  }
  Eigen::Isometry3d noisy = truth;
  noisy.translation() += position_;
  // About the vehicle's own axes: its roll and pitch errors stay within
  // their bound at any heading (about the world's, a heading of 45 degrees
  // would share both between roll and pitch, each up to 2.1 degrees).
  noisy.linear() = truth.linear() * (Eigen::AngleAxisd(angles_.z(), Eigen::Vector3d::UnitZ()) *
                                     Eigen::AngleAxisd(angles_.y(), Eigen::Vector3d::UnitY()) *
                                     Eigen::AngleAxisd(angles_.x(), Eigen::Vector3d::UnitX()))
                                        .toRotationMatrix();
  return noisy;
}

}  // namespace ipp::sim
