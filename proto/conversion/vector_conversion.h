#pragma once

#include <Eigen/Core>

#include "ipp/v1/geometry.pb.h"

namespace ipp::conversion {

// Eigen vectors to and from the wire's Vector3, for every side of the
// contract (server, CLI, simulator).
inline ipp::v1::Vector3 to_proto(const Eigen::Vector3d& v) {
  ipp::v1::Vector3 out;
  out.set_x(v.x());
  out.set_y(v.y());
  out.set_z(v.z());
  return out;
}

inline Eigen::Vector3d from_proto(const ipp::v1::Vector3& v) {
  return {v.x(), v.y(), v.z()};
}

}  // namespace ipp::conversion
