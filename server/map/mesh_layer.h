#pragma once

#include <Eigen/Core>

#include <unordered_map>
#include <unordered_set>
#include <vector>

#include "tsdf_layer.h"

namespace ipp::map {

// Triangles as vertex triples, outward faces counter-clockwise (normals point
// to positive distance, towards the observer).
struct Mesh {
  std::vector<Eigen::Vector3f> vertices;  // 3 per triangle
  std::size_t triangle_count() const { return vertices.size() / 3; }
};

// Iso-surface of the TSDF, extracted per block and refreshed only where the
// TSDF changed. Cells are the cubes between eight observed voxel centres, each
// split into six tetrahedra around its main diagonal (marching tetrahedra, the
// table-free member of the marching cubes family): the split is the same in
// every cell, so the surface is watertight and has no ambiguous cases.
class MeshLayer {
 public:
  explicit MeshLayer(const TsdfLayer& tsdf) : tsdf_(tsdf) {}

  // Marks blocks whose voxels changed; their cells and those of the lower
  // neighbours that share their voxels are re-meshed on the next update().
  void mark_changed(const std::vector<BlockIndex>& blocks);
  // Re-meshes the marked blocks; returns how many.
  std::size_t update();
  // The whole mesh (call update() first for the newest).
  Mesh assemble() const;
  std::size_t triangle_count() const;

 private:
  void mesh_block(const BlockIndex& index, Mesh& out) const;

  const TsdfLayer& tsdf_;
  std::unordered_set<BlockIndex, IndexHash> dirty_;
  std::unordered_map<BlockIndex, Mesh, IndexHash> meshes_;
};

}  // namespace ipp::map
