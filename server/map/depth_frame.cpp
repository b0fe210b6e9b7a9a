#include "depth_frame.h"

#include <cmath>
#include <cstring>
#include <limits>
#include <stdexcept>

namespace ipp::map {

std::vector<float> decode_depth(std::string_view data, DepthEncoding encoding, int width,
                                int height) {
  const std::size_t pixels = static_cast<std::size_t>(width) * static_cast<std::size_t>(height);
  if (data.size() != pixels * bytes_per_pixel(encoding)) {
    throw std::invalid_argument("depth data size does not match the image size");
  }
  constexpr float kNoMeasurement = std::numeric_limits<float>::quiet_NaN();
  std::vector<float> depth(pixels);
  if (encoding == DepthEncoding::kFloat32Metres) {
    std::memcpy(depth.data(), data.data(), data.size());  // x86-64 and ARM64 are little-endian
    for (float& d : depth) {
      if (!(d > 0.0f)) d = kNoMeasurement;  // also catches NaN
    }
    return depth;
  }
  for (std::size_t i = 0; i < pixels; ++i) {
    uint16_t millimetres = 0;
    std::memcpy(&millimetres, data.data() + 2 * i, 2);
    depth[i] = millimetres == 0 ? kNoMeasurement : static_cast<float>(millimetres) * 1e-3f;
  }
  return depth;
}

}  // namespace ipp::map
