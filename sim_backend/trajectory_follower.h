#pragma once

#include <Eigen/Core>
#include <vector>

namespace ipp::sim {

// One sample of a reference trajectory, timed from the segment's start.
struct ReferencePoint {
  double time_s = 0.0;
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  double yaw_rad = 0.0;
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();
};

struct DynamicLimits {
  double max_velocity_mps = 1.0;
  double max_acceleration_mps2 = 1.0;
  double max_yaw_rate_radps = 1.5707963267948966;
};

// The vehicle's flight: follows a timed reference (cubic between samples,
// from their positions and velocities), but never faster, harder or turning
// quicker than its limits allow, so an infeasible reference shows up as
// tracking error instead of an impossible motion.
class TrajectoryFollower {
 public:
  TrajectoryFollower(const DynamicLimits& limits, const Eigen::Vector3d& position, double yaw_rad);

  // Starts flying `reference`; its clock starts now.
  void follow(std::vector<ReferencePoint> reference);
  // Advances the vehicle by `dt_s`.
  void step(double dt_s);
  // The reference's clock has run out and the vehicle has caught up with
  // its last point (or a segment without points was given).
  bool done() const;

  const Eigen::Vector3d& position() const { return position_; }
  const Eigen::Vector3d& velocity() const { return velocity_; }
  double yaw_rad() const { return yaw_; }
  // Distance between the vehicle and where the reference wants it now.
  double tracking_error_m() const;

 private:
  ReferencePoint reference_at(double time_s) const;

  DynamicLimits limits_;
  Eigen::Vector3d position_;
  Eigen::Vector3d velocity_ = Eigen::Vector3d::Zero();
  double yaw_;
  std::vector<ReferencePoint> reference_;
  double clock_s_ = 0.0;
};

// The angle in (-pi, pi] equivalent to `angle_rad`.
double wrap_angle(double angle_rad);

}  // namespace ipp::sim
