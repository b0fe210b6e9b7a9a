#pragma once

#include <Eigen/Core>

#include <filesystem>
#include <vector>

#include "sim_backend/evaluation.h"

namespace ipp::client {

// The ground-truth surface points with what the map says at each: a binary
// PLY whose vertices carry the colour of their error (green at none, red at
// the truncation distance, blue where the map has no distance) and the error
// itself as `error_m` (-1 where the map has no distance), so that a viewer
// shows where the reconstruction is off or missing.
void write_surface_error_cloud(const std::vector<Eigen::Vector3d>& points,
                               const std::vector<sim::MapSample>& samples, double truncation_m,
                               const std::filesystem::path& path);

}  // namespace ipp::client
