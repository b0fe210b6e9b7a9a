#pragma once

#include <string>

#include "mesh_layer.h"

namespace ipp::map {

// Binary little-endian PLY with shared vertices (identical positions are
// merged) and triangle faces; opens in MeshLab, CloudCompare, Blender.
std::string to_binary_ply(const Mesh& mesh);

}  // namespace ipp::map
