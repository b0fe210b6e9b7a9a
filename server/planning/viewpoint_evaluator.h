#pragma once

#include <vector>

#include "gains/gain.h"
#include "visibility.h"

namespace ipp::planning {

struct ViewpointGain {
  double gain = 0.0;
  double yaw = 0.0;
};

// The gain of a viewpoint at its best yaw: voxels are cast once over the full
// circle and binned by yaw section; the camera's horizontal field of view
// spans several neighbouring sections, and the best such window is chosen
// greedily (yaw optimisation, as in the paper). A window counts only the
// voxels inside the camera's frustum at its yaw: the cast band holds the
// vertical field of view at every azimuth, while a pinhole image's reach in
// elevation falls towards its sides (from 36.9 to 27.9 degrees for the
// paper's camera), and counting those corners would leave gain at a pose the
// camera has just seen from there. Where the horizontal field of view is not
// a whole number of sections, a window spans the sections it reaches into
// and counts the voxels within the image's sides alone.
class ViewpointEvaluator {
 public:
  ViewpointEvaluator(const map::TsdfLayer& tsdf, const Gain& gain, const ViewConfig& view,
                     double horizontal_fov_rad, CastMode mode = CastMode::kIterative);

  // Among equally good yaws, the one nearest `preferred_yaw` (for a new node,
  // the direction it is reached in: with nothing to gain the camera looks
  // where the vehicle flies). Not const: it casts into buffers it keeps.
  ViewpointGain evaluate(const Eigen::Vector3d& position, double preferred_yaw);
  // The gain of each yaw window (evaluate() chooses among them).
  std::vector<ViewpointGain> gains_by_yaw(const Eigen::Vector3d& position);

 private:
  // Yaw of the window of sections first .. first + window_ - 1.
  double window_yaw(int first) const;

  const map::TsdfLayer& tsdf_;
  const Gain& gain_;
  VisibilityCaster caster_;
  VisibilityCaster::Buffers buffers_;
  CastMode mode_;
  int sections_;
  int window_;
  // Per window: the camera's forward axis and the tangent of half the
  // vertical field of view.
  std::vector<Eigen::Vector2d> forward_;
  double tan_half_vertical_fov_;
  // Whether the window's sections lie wholly within the image's sides, and
  // if not, the tangent of half the horizontal field of view.
  bool whole_sections_;
  double tan_half_horizontal_fov_;
};

}  // namespace ipp::planning
