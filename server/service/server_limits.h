#pragma once

#include <cstdint>

namespace ipp::service {

// Bounds on what clients may ask of the server; every one is configurable
// in the server's YAML (`limits:`).
struct ServerLimits {
  uint32_t max_sessions = 16;
  uint32_t max_message_bytes = 32u << 20;
  uint32_t max_image_pixels = 4096u * 4096u;
  uint32_t max_query_points = 1'000'000;
  // Longest side of a session's map bounds.
  double max_map_extent_m = 1000.0;
  double max_camera_range_m = 100.0;
};

}  // namespace ipp::service
