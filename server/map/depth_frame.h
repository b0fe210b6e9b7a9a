#pragma once

#include <Eigen/Geometry>

#include <cstdint>
#include <string_view>
#include <vector>

namespace ipp::map {

// Pinhole depth camera; optical frame z forward, x right, y down.
struct PinholeCamera {
  int width = 0;
  int height = 0;
  double fx = 0.0;
  double fy = 0.0;
  double cx = 0.0;
  double cy = 0.0;
  double min_range_m = 0.1;
  double max_range_m = 5.0;
};

// One depth image in metres, row-major from the top-left pixel, planar depth
// along the optical axis. NaN marks a pixel without a measurement; a value
// beyond max_range_m (or +inf) says nothing is within range along that
// pixel's ray, which the map carves as free space up to max_range_m less its
// truncation distance, in planar depth.
struct DepthFrame {
  PinholeCamera camera;
  Eigen::Isometry3d world_from_camera = Eigen::Isometry3d::Identity();
  std::vector<float> depth_m;
};

enum class DepthEncoding { kFloat32Metres, kUint16Millimetres };

inline std::size_t bytes_per_pixel(DepthEncoding encoding) {
  return encoding == DepthEncoding::kFloat32Metres ? 4 : 2;
}

// Decodes little-endian pixels: float32 0, negative and NaN become NaN, +inf
// stays; uint16 0 becomes NaN. `data` must hold width * height pixels.
std::vector<float> decode_depth(std::string_view data, DepthEncoding encoding, int width,
                                int height);

}  // namespace ipp::map
