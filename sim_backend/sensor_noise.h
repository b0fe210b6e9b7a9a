#pragma once

#include <Eigen/Geometry>

#include <random>
#include <vector>

namespace ipp::sim {

// Depth noise of the paper's simulation (§VI): z + N(mu, sigma) with
// mu = sigma = k z^2 (k = 0.0024 by default). Pixels without a return stay.
class DepthNoise {
 public:
  DepthNoise(double coefficient, uint64_t seed) : coefficient_(coefficient), rng_(seed) {}
  void apply(std::vector<float>& depth);

 private:
  double coefficient_;
  std::mt19937_64 rng_;
};

struct PoseNoiseLimits {
  double position_m = 0.05;
  double roll_pitch_rad = 1.5 * 3.14159265358979 / 180.0;
  double yaw_rad = 5.0 * 3.14159265358979 / 180.0;
  // Step of the random walk per call, as a fraction of each limit.
  double step_fraction = 0.1;
};

// State-estimation error as a bounded random walk: the position offset stays
// within a sphere, roll, pitch and yaw offsets within their limits. The
// vehicle flies its true pose; frames are sent with the noisy one.
class PoseNoise {
 public:
  PoseNoise(const PoseNoiseLimits& limits, uint64_t seed) : limits_(limits), rng_(seed) {}

  // Advances the walk one step and returns the noisy pose of `truth`.
  Eigen::Isometry3d apply(const Eigen::Isometry3d& truth);

  const Eigen::Vector3d& position_offset() const { return position_; }
  const Eigen::Vector3d& angle_offsets() const { return angles_; }  // roll, pitch, yaw

 private:
  PoseNoiseLimits limits_;
  std::mt19937_64 rng_;
  Eigen::Vector3d position_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d angles_ = Eigen::Vector3d::Zero();
};

}  // namespace ipp::sim
