#pragma once

#include <algorithm>

namespace ipp::planning {

// Which distances to non-traversable space a path may pass. Once clear of the
// collision radius it must stay so; a path starting inside it (the vehicle,
// after later frames put a surface closer than when its segment was planned)
// may leave but not approach: until clear, no distance may fall below the
// largest before it by more than `tolerance` (the field's steps along a
// path), nor reach an obstacle.
class ClearanceRule {
 public:
  ClearanceRule(double radius_m, double tolerance_m) : radius_(radius_m), tolerance_(tolerance_m) {}

  bool admits(double distance_m) {
    // Whatever the radius, even none.
    if (distance_m <= 0.0) return false;
    if (distance_m >= radius_) {
      floor_ = radius_;
      return true;
    }
    if (distance_m < floor_ - tolerance_ || floor_ >= radius_) return false;
    floor_ = std::max(floor_, distance_m);
    return true;
  }
  // What the distance may fall to before the next check fails it.
  double floor() const { return floor_ >= radius_ ? radius_ : floor_ - tolerance_; }

 private:
  double radius_;
  double tolerance_;
  double floor_ = 0.0;
};

}  // namespace ipp::planning
