#pragma once

#include <Eigen/Core>

#include <unordered_map>
#include <unordered_set>
#include <vector>

#include "stop_request.h"
#include "tsdf_layer.h"

namespace ipp::map {

// Triangles as vertex triples, outward faces counter-clockwise (normals point
// to positive distance, towards the observer).
struct Mesh {
  std::vector<Eigen::Vector3f> vertices;  // 3 per triangle
  std::size_t triangle_count() const { return vertices.size() / 3; }
};

// Blocks to re-mesh with a copy of the TSDF blocks their cells read, so that
// they can be meshed while the map goes on integrating frames.
struct MeshJob {
  std::vector<BlockIndex> blocks;
  TsdfLayer tsdf;
  // One per block meshed, in order: all of them unless the run was
  // stopped; and how long that took.
  std::vector<Mesh> meshes;
  double seconds = 0.0;
  bool complete() const { return meshes.size() == blocks.size(); }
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
  // The same in three steps, of which only the first and the last need the
  // TSDF as it is: the marked blocks, unmarked, with what they read copied;
  // their meshing, from the copy, which `stop` may end early; its results
  // stored (blocks marked again meanwhile, and those a stopped run did not
  // reach, stay marked).
  MeshJob take_job();
  static void run(MeshJob& job, const StopRequest& stop = {});
  void store(MeshJob&& job);
  // The whole mesh (call update() first for the newest).
  Mesh assemble() const;
  std::size_t triangle_count() const;

 private:
  std::vector<BlockIndex> take_marked();
  static std::vector<Mesh> mesh_blocks(const TsdfLayer& tsdf, const std::vector<BlockIndex>& blocks,
                                       const StopRequest& stop);
  static void mesh_block(const TsdfLayer& tsdf, const BlockIndex& index, Mesh& out);
  void store(const std::vector<BlockIndex>& blocks, std::vector<Mesh>& meshes);

  const TsdfLayer& tsdf_;
  std::unordered_set<BlockIndex, IndexHash> dirty_;
  std::unordered_map<BlockIndex, Mesh, IndexHash> meshes_;
};

}  // namespace ipp::map
