#include "mesh_layer.h"

#include <Eigen/Geometry>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <memory>

namespace ipp::map {
namespace {

// Corner c of a cell sits at offset (c & 1, c >> 1 & 1, c >> 2 & 1).
constexpr std::array<std::array<int, 4>, 6> kTetrahedra = {
    {{0, 1, 3, 7}, {0, 3, 2, 7}, {0, 2, 6, 7}, {0, 6, 4, 7}, {0, 4, 5, 7}, {0, 5, 1, 7}}};

struct Corner {
  Eigen::Vector3f position;
  float distance;
};

// Where the surface crosses the edge between an inside and an outside
// corner, computed from the inside one whichever comes first: the cells and
// tetrahedra sharing the edge then agree on it to the bit, and so share the
// vertex.
Eigen::Vector3f crossing(const Corner& a, const Corner& b) {
  const Corner& in = a.distance < 0.0f ? a : b;
  const Corner& out = a.distance < 0.0f ? b : a;
  const float t = in.distance / (in.distance - out.distance);
  return in.position + t * (out.position - in.position);
}

// Emits the triangle, turned so that its normal points from `inside` to
// `outside`.
void emit(const Eigen::Vector3f& p0, const Eigen::Vector3f& p1, const Eigen::Vector3f& p2,
          const Eigen::Vector3f& towards_outside, Mesh& out) {
  const Eigen::Vector3f normal = (p1 - p0).cross(p2 - p0);
  if (normal.squaredNorm() < 1e-20f) return;  // degenerate
  out.vertices.push_back(p0);
  if (normal.dot(towards_outside) >= 0.0f) {
    out.vertices.push_back(p1);
    out.vertices.push_back(p2);
  } else {
    out.vertices.push_back(p2);
    out.vertices.push_back(p1);
  }
}

void mesh_tetrahedron(const std::array<Corner, 4>& c, Mesh& out) {
  std::array<int, 4> inside{};
  std::array<int, 4> outside{};
  int n_in = 0;
  int n_out = 0;
  Eigen::Vector3f in_centre = Eigen::Vector3f::Zero();
  Eigen::Vector3f out_centre = Eigen::Vector3f::Zero();
  for (int i = 0; i < 4; ++i) {
    if (c[i].distance < 0.0f) {
      inside[n_in++] = i;
      in_centre += c[i].position;
    } else {
      outside[n_out++] = i;
      out_centre += c[i].position;
    }
  }
  if (n_in == 0 || n_out == 0) return;
  const Eigen::Vector3f direction = out_centre / n_out - in_centre / n_in;
  if (n_in == 1 || n_out == 1) {
    // One corner alone on its side: a triangle across its three edges.
    const int lone = n_in == 1 ? inside[0] : outside[0];
    const auto& others = n_in == 1 ? outside : inside;
    emit(crossing(c[lone], c[others[0]]), crossing(c[lone], c[others[1]]),
         crossing(c[lone], c[others[2]]), direction, out);
    return;
  }
  // Two against two: a quad across the four edges between the pairs.
  const Eigen::Vector3f a = crossing(c[inside[0]], c[outside[0]]);
  const Eigen::Vector3f b = crossing(c[inside[0]], c[outside[1]]);
  const Eigen::Vector3f d = crossing(c[inside[1]], c[outside[0]]);
  const Eigen::Vector3f e = crossing(c[inside[1]], c[outside[1]]);
  emit(a, b, e, direction, out);
  emit(a, e, d, direction, out);
}

}  // namespace

void MeshLayer::mark_changed(const std::vector<BlockIndex>& blocks) {
  for (const auto& block : blocks) {
    for (int corner = 0; corner < 8; ++corner) {
      dirty_.insert(block - BlockIndex(corner & 1, (corner >> 1) & 1, (corner >> 2) & 1));
    }
  }
}

std::vector<BlockIndex> MeshLayer::take_marked() {
  std::vector<BlockIndex> blocks(dirty_.begin(), dirty_.end());
  dirty_.clear();
  return blocks;
}

std::vector<Mesh> MeshLayer::mesh_blocks(const TsdfLayer& tsdf,
                                         const std::vector<BlockIndex>& blocks,
                                         const StopRequest& stop) {
  std::vector<Mesh> meshes(blocks.size());
  std::size_t meshed = 0;
  while (meshed < blocks.size() && !stop_requested(stop)) {
    const std::size_t end = std::min(blocks.size(), meshed + kBlocksBetweenStopChecks);
#pragma omp parallel for schedule(dynamic, 2)
    for (std::size_t i = meshed; i < end; ++i) mesh_block(tsdf, blocks[i], meshes[i]);
    meshed = end;
  }
  meshes.resize(meshed);
  return meshes;
}

void MeshLayer::store(const std::vector<BlockIndex>& blocks, std::vector<Mesh>& meshes) {
  dirty_.insert(blocks.begin() + static_cast<std::ptrdiff_t>(meshes.size()), blocks.end());
  for (std::size_t i = 0; i < meshes.size(); ++i) {
    if (meshes[i].vertices.empty()) {
      meshes_.erase(blocks[i]);
    } else {
      meshes_[blocks[i]] = std::move(meshes[i]);
    }
  }
}

std::size_t MeshLayer::update() {
  const std::vector<BlockIndex> blocks = take_marked();
  std::vector<Mesh> meshes = mesh_blocks(tsdf_, blocks, {});
  store(blocks, meshes);
  return blocks.size();
}

MeshJob MeshLayer::take_job() {
  MeshJob job{take_marked(), TsdfLayer(tsdf_.config()), {}, 0.0};
  // A block's cells reach into its upper neighbours.
  for (const BlockIndex& block : job.blocks) {
    for (int corner = 0; corner < 8; ++corner) {
      const BlockIndex read = block + BlockIndex(corner & 1, (corner >> 1) & 1, (corner >> 2) & 1);
      const TsdfBlock* source = tsdf_.block(read);
      if (source != nullptr && job.tsdf.block(read) == nullptr) {
        job.tsdf.insert(read, std::make_unique<TsdfBlock>(*source));
      }
    }
  }
  return job;
}

void MeshLayer::run(MeshJob& job, const StopRequest& stop) {
  const auto start = std::chrono::steady_clock::now();
  job.meshes = mesh_blocks(job.tsdf, job.blocks, stop);
  job.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

void MeshLayer::store(MeshJob&& job) {
  store(job.blocks, job.meshes);
}

void MeshLayer::mesh_block(const TsdfLayer& tsdf, const BlockIndex& index, Mesh& out) {
  if (tsdf.block(index) == nullptr) return;
  const VoxelIndex first = VoxelGrid::first_voxel_of(index);
  const auto& grid = tsdf.grid();
  const float max_jump = static_cast<float>(2.0 * std::sqrt(3.0) * grid.voxel_size());
  std::array<Corner, 8> corners;
  for (int linear = 0; linear < kBlockVoxels; ++linear) {
    const VoxelIndex base = first + VoxelGrid::local_of(linear);
    bool observed = true;
    bool positive = false;
    bool negative = false;
    for (int c = 0; c < 8 && observed; ++c) {
      const VoxelIndex voxel = base + VoxelIndex(c & 1, (c >> 1) & 1, (c >> 2) & 1);
      const VoxelSample sample = tsdf.voxel(voxel);
      observed = sample.state != VoxelState::kUnknown;
      corners[c] = {grid.centre_of(voxel).cast<float>(), sample.distance_m};
      (sample.distance_m < 0.0f ? negative : positive) = true;
    }
    if (!observed || !positive || !negative) continue;
    // A distance field changes by at most the cell diagonal across a cell;
    // a larger jump is a carved ray meeting an occluded band (a silhouette),
    // not a surface.
    float low = corners[0].distance;
    float high = low;
    for (const auto& corner : corners) {
      low = std::min(low, corner.distance);
      high = std::max(high, corner.distance);
    }
    if (high - low > max_jump) continue;
    for (const auto& tetrahedron : kTetrahedra) {
      mesh_tetrahedron({corners[tetrahedron[0]], corners[tetrahedron[1]], corners[tetrahedron[2]],
                        corners[tetrahedron[3]]},
                       out);
    }
  }
}

Mesh MeshLayer::assemble() const {
  // Block order is made deterministic so that the same map gives the same file.
  std::vector<BlockIndex> order;
  order.reserve(meshes_.size());
  for (const auto& [index, mesh] : meshes_) order.push_back(index);
  std::sort(order.begin(), order.end(), [](const BlockIndex& a, const BlockIndex& b) {
    return std::lexicographical_compare(a.data(), a.data() + 3, b.data(), b.data() + 3);
  });
  Mesh out;
  for (const auto& index : order) {
    const auto& vertices = meshes_.at(index).vertices;
    out.vertices.insert(out.vertices.end(), vertices.begin(), vertices.end());
  }
  return out;
}

std::size_t MeshLayer::triangle_count() const {
  std::size_t count = 0;
  for (const auto& [index, mesh] : meshes_) count += mesh.triangle_count();
  return count;
}

}  // namespace ipp::map
