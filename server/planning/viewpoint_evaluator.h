#pragma once

#include "gains/gain.h"
#include "visibility.h"

namespace ipp::planning {

struct ViewpointGain {
  double gain = 0.0;
  double yaw = 0.0;
};

// The gain of a viewpoint at its best yaw: voxels are cast once over the full
// circle and summed per yaw section; the camera's horizontal field of view
// spans several neighbouring sections, and the best such window is chosen
// greedily (yaw optimisation, as in the paper).
class ViewpointEvaluator {
 public:
  ViewpointEvaluator(const map::TsdfLayer& tsdf, const Gain& gain, const ViewConfig& view,
                     double horizontal_fov_rad, CastMode mode = CastMode::kIterative);

  // Among equally good yaws, the one nearest `preferred_yaw` (for a new node,
  // the direction it is reached in: with nothing to gain the camera looks
  // where the vehicle flies). Not const: it casts into buffers it keeps.
  ViewpointGain evaluate(const Eigen::Vector3d& position, double preferred_yaw);

 private:
  const map::TsdfLayer& tsdf_;
  const Gain& gain_;
  VisibilityCaster caster_;
  VisibilityCaster::Buffers buffers_;
  CastMode mode_;
  int sections_;
  int window_;
};

}  // namespace ipp::planning
