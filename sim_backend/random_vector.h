#pragma once

#include <Eigen/Core>

namespace ipp::sim {

// Three draws in a fixed order, z first. The order in which a constructor's
// arguments are evaluated is the compiler's choice, so the same seed could
// give other runs built elsewhere; z first is the order GCC chose, which the
// figures so far were measured with.
template <typename Distribution, typename Engine>
Eigen::Vector3d random_vector(Distribution& distribution, Engine& engine) {
  const double z = distribution(engine);
  const double y = distribution(engine);
  const double x = distribution(engine);
  return {x, y, z};
}

}  // namespace ipp::sim
