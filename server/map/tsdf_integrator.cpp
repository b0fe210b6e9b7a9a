#include "tsdf_integrator.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <memory>
#include <optional>

namespace ipp::map {
namespace {

constexpr int kBaseline = 2;             // pixels between normal samples
constexpr float kDiscontinuity = 0.25f;  // relative depth jump that breaks a surface
constexpr float kMinScale = 0.05f;

struct BlockWork {
  BlockIndex index;
  TsdfBlock* existing = nullptr;
  std::unique_ptr<TsdfBlock> fresh;
  // One bit per voxel: a measured point of this frame lies inside it.
  std::vector<uint64_t> measured;
  std::vector<uint16_t> state_changes;
  std::size_t voxels_updated = 0;
};

// What a frame says about one voxel's distance to the surface.
struct Observation {
  float sdf = 0.0f;
  float weight = 0.0f;
};

// The frustum's planes in the camera frame as inward normals through the
// origin (sides) plus the far plane z = far.
struct Frustum {
  std::array<Eigen::Vector3d, 4> side_normals;
  double far = 0.0;

  bool meets_sphere(const Eigen::Vector3d& centre, double radius) const {
    if (centre.z() < -radius || centre.z() > far + radius) return false;
    return std::all_of(side_normals.begin(), side_normals.end(),
                       [&](const Eigen::Vector3d& n) { return n.dot(centre) >= -radius; });
  }
};

Frustum make_frustum(const PinholeCamera& camera, double far) {
  // Rays through the image corners; consecutive cross products give inward
  // side normals.
  const double left = -camera.cx / camera.fx;
  const double right = (camera.width - camera.cx) / camera.fx;
  const double top = -camera.cy / camera.fy;
  const double bottom = (camera.height - camera.cy) / camera.fy;
  const std::array<Eigen::Vector3d, 4> corners = {
      Eigen::Vector3d(left, top, 1), Eigen::Vector3d(right, top, 1),
      Eigen::Vector3d(right, bottom, 1), Eigen::Vector3d(left, bottom, 1)};
  Frustum frustum;
  for (int i = 0; i < 4; ++i) {
    frustum.side_normals[i] = corners[i].cross(corners[(i + 1) % 4]).normalized();
  }
  frustum.far = far;
  // Orient the normals towards the optical axis.
  for (auto& n : frustum.side_normals) {
    if (n.z() < 0) n = -n;
  }
  return frustum;
}

// Unit-depth ray components of the pixel columns and rows.
struct PixelRays {
  std::vector<float> x;
  std::vector<float> y;

  explicit PixelRays(const PinholeCamera& camera) : x(camera.width), y(camera.height) {
    for (int u = 0; u < camera.width; ++u) {
      x[u] = static_cast<float>((u + 0.5 - camera.cx) / camera.fx);
    }
    for (int v = 0; v < camera.height; ++v) {
      y[v] = static_cast<float>((v + 0.5 - camera.cy) / camera.fy);
    }
  }
};

// The point a pixel measured, in the camera frame; NaN when it has none or
// lies outside the image.
Eigen::Vector3f measured_point(const DepthFrame& frame, const PixelRays& rays, int u, int v) {
  const auto& camera = frame.camera;
  if (u < 0 || v < 0 || u >= camera.width || v >= camera.height) {
    return Eigen::Vector3f::Constant(NAN);
  }
  const float depth = frame.depth_m[static_cast<std::size_t>(v) * camera.width + u];
  if (!(depth >= camera.min_range_m && depth <= camera.max_range_m)) {
    return Eigen::Vector3f::Constant(NAN);
  }
  return {rays.x[u] * depth, rays.y[v] * depth, depth};
}

// The tangent along one image axis from the neighbours at +-kBaseline
// pixels, preferring the side whose depth jumps least; nothing across a depth
// discontinuity on both sides.
std::optional<Eigen::Vector3f> tangent(const Eigen::Vector3f& centre, const Eigen::Vector3f& ahead,
                                       const Eigen::Vector3f& behind) {
  const float limit = kDiscontinuity * centre.z();
  const float jump_ahead = std::abs(ahead.z() - centre.z());
  const float jump_behind = std::abs(behind.z() - centre.z());
  const bool ahead_ok = jump_ahead <= limit;  // false for NaN
  const bool behind_ok = jump_behind <= limit;
  if (ahead_ok && (!behind_ok || jump_ahead <= jump_behind)) return ahead - centre;
  if (behind_ok) return centre - behind;
  return std::nullopt;
}

// Per pixel, the factor that turns the planar depth difference along its
// ray into the distance to the local surface plane, |r . n| with r the
// pixel's ray scaled to unit depth and n the surface normal from the
// neighbouring measurements. Without it, voxels seen at grazing angles get
// distances many times too large and the zero crossing drifts. Pixels without
// a usable normal keep the plain planar difference (factor 1).
std::vector<float> surface_distance_scale(const DepthFrame& frame) {
  const auto& camera = frame.camera;
  const PixelRays rays(camera);
  std::vector<float> scale(frame.depth_m.size(), 1.0f);
#pragma omp parallel for schedule(static)
  for (int v = 0; v < camera.height; ++v) {
    for (int u = 0; u < camera.width; ++u) {
      const Eigen::Vector3f centre = measured_point(frame, rays, u, v);
      if (std::isnan(centre.z())) continue;
      const auto along_u = tangent(centre, measured_point(frame, rays, u + kBaseline, v),
                                   measured_point(frame, rays, u - kBaseline, v));
      if (!along_u) continue;
      const auto along_v = tangent(centre, measured_point(frame, rays, u, v + kBaseline),
                                   measured_point(frame, rays, u, v - kBaseline));
      if (!along_v) continue;
      const Eigen::Vector3f normal = along_u->cross(*along_v);
      const float norm = normal.norm();
      if (!(norm > 0.0f)) continue;
      const Eigen::Vector3f ray(rays.x[u], rays.y[v], 1.0f);
      scale[static_cast<std::size_t>(v) * camera.width + u] =
          std::max(kMinScale, std::abs(ray.dot(normal)) / norm);
    }
  }
  return scale;
}

class BlockUpdater {
 public:
  BlockUpdater(const DepthFrame& frame, const TsdfLayer& layer)
      : frame_(frame),
        scale_(surface_distance_scale(frame)),
        camera_(frame.camera),
        camera_from_world_(frame.world_from_camera.inverse()),
        voxel_size_(static_cast<float>(layer.grid().voxel_size())),
        truncation_(layer.truncation_m()),
        max_weight_(static_cast<float>(layer.config().max_weight)),
        classifier_(layer.classifier()),
        // One above the threshold: a voxel whose points moved away (pose
        // drift, a moving object) is released by two frames that see it free.
        evidence_cap_(static_cast<uint8_t>(std::min(255, layer.classifier().held_evidence + 1))),
        carving_(layer.config().free_space_carving),
        grid_(layer.grid()) {}

  // A block the layer lacks is made at its first observed voxel: most of
  // the frustum's candidates see none, and each is some 30 kB.
  void update(BlockWork& work) const {
    TsdfBlock* block = work.existing;
    const Eigen::Matrix3f rotation = camera_from_world_.rotation().cast<float>();
    const Eigen::Vector3f step_x = rotation.col(0) * voxel_size_;
    const Eigen::Vector3f step_y = rotation.col(1) * voxel_size_;
    const Eigen::Vector3f step_z = rotation.col(2) * voxel_size_;
    const Eigen::Vector3f origin =
        (camera_from_world_ * grid_.centre_of(VoxelGrid::first_voxel_of(work.index))).cast<float>();
    const uint64_t* measured = work.measured.empty() ? nullptr : work.measured.data();
    int linear = 0;
    for (int k = 0; k < kBlockSide; ++k) {
      for (int j = 0; j < kBlockSide; ++j) {
        Eigen::Vector3f p =
            origin + step_y * static_cast<float>(j) + step_z * static_cast<float>(k);
        for (int i = 0; i < kBlockSide; ++i, ++linear, p += step_x) {
          Observation observation;
          const bool observed = observe(p, observation);
          const bool measured_inside =
              measured != nullptr && ((measured[linear >> 6] >> (linear & 63)) & 1) != 0;
          if (observed || measured_inside) {
            if (block == nullptr) {
              work.fresh = std::make_unique<TsdfBlock>(truncation_, classifier_);
              block = work.fresh.get();
            }
            apply(*block, linear, observed ? &observation : nullptr, measured_inside, work);
          }
        }
      }
    }
  }

 private:
  // What the frame says about the voxel centred at `p` (camera frame): false
  // when nothing (outside the image, no return, occluded, or free space
  // while carving is off).
  [[gnu::always_inline]] bool observe(const Eigen::Vector3f& p, Observation& observation) const {
    const float z = p.z();
    if (z < min_range_) return false;
    const float u = fx_ * p.x() / z + cx_;
    const float v = fy_ * p.y() / z + cy_;
    if (!(u >= 0.0f && v >= 0.0f && u < camera_.width && v < camera_.height)) return false;
    const std::size_t pixel =
        static_cast<std::size_t>(v) * camera_.width + static_cast<std::size_t>(u);
    const float depth = interpolated_depth(u, v, pixel);
    if (!(depth >= min_range_)) return false;  // no measurement (NaN) or too close
    if (depth > max_range_) {
      // Nothing within range along this ray: free, but only up to one
      // truncation short of the range, since a surface just beyond it would
      // give those voxels a smaller distance.
      if (!carving_ || z > max_range_ - truncation_) return false;
      observation = {truncation_, 1.0f / (max_range_ * max_range_)};
      return true;
    }
    // The surface-plane correction holds near the measured point only:
    // further along the ray the surface may curve away (a silhouette), so
    // beyond the band the planar difference decides.
    const float planar = depth - z;
    if (planar < -truncation_) return false;  // occluded
    if (planar > truncation_) {
      if (!carving_) return false;
      observation.sdf = truncation_;
    } else {
      // The scale exceeds one towards the image's edges (the ray is longer
      // than its depth), so the distance along the normal can outgrow the
      // band: it is truncated in front, and behind is occluded as above.
      const float sdf = planar * scale_[pixel];
      if (sdf <= -truncation_) return false;
      observation.sdf = std::min(sdf, truncation_);
    }
    // Depths below a voxel, which a camera with no minimum range may
    // report, weigh as a voxel's: the weight stays finite.
    observation.weight = 1.0f / std::max(depth * depth, voxel_size_ * voxel_size_);
    if (observation.sdf < -voxel_size_) {
      observation.weight *= (truncation_ + observation.sdf) / (truncation_ - voxel_size_);
    }
    return true;
  }

  // Bilinear depth at the voxel's exact projection where the four pixels
  // around it see one surface; the nearest pixel's depth otherwise. On a
  // slanted surface the nearest pixel alone is off by up to half a pixel's
  // depth change.
  float interpolated_depth(float u, float v, std::size_t nearest) const {
    const float nearest_depth = frame_.depth_m[nearest];
    const float x = u - 0.5f;
    const float y = v - 0.5f;
    if (x < 0.0f || y < 0.0f || x >= camera_.width - 1 || y >= camera_.height - 1) {
      return nearest_depth;
    }
    const int x0 = static_cast<int>(x);
    const int y0 = static_cast<int>(y);
    const std::size_t i00 = static_cast<std::size_t>(y0) * camera_.width + x0;
    const float d00 = frame_.depth_m[i00];
    const float d10 = frame_.depth_m[i00 + 1];
    const float d01 = frame_.depth_m[i00 + camera_.width];
    const float d11 = frame_.depth_m[i00 + camera_.width + 1];
    const float low = std::min(std::min(d00, d10), std::min(d01, d11));
    const float high = std::max(std::max(d00, d10), std::max(d01, d11));
    // NaN in any corner fails this test too.
    if (!(high - low <= kDiscontinuity * low) || !(high <= camera_.max_range_m)) {
      return nearest_depth;
    }
    const float tx = x - x0;
    const float ty = y - y0;
    return (d00 * (1 - tx) + d10 * tx) * (1 - ty) + (d01 * (1 - tx) + d11 * tx) * ty;
  }

  // The weighted average of eq. (2) and the surface evidence: up for a frame
  // that measured a point inside the voxel, down for one that saw it free.
  void apply(TsdfBlock& block, int i, const Observation* observation, bool measured_inside,
             BlockWork& work) const {
    const float old_weight = block.weight(i);
    const float old_distance = block.distance(i);
    const uint8_t old_evidence = block.evidence(i);
    const VoxelState old_state = block.state(i);
    float new_weight = old_weight;
    float new_distance = old_distance;
    if (observation != nullptr) {
      new_weight = old_weight + observation->weight;
      new_distance =
          (old_weight * old_distance + observation->weight * observation->sdf) / new_weight;
      block.merge(i, new_distance, observation->sdf, std::min(new_weight, max_weight_));
    }
    uint8_t new_evidence = old_evidence;
    if (measured_inside) {
      new_evidence = std::min<uint8_t>(evidence_cap_, old_evidence + 1);
    } else if (observation->sdf >= voxel_size_ && old_evidence > 0) {
      new_evidence = old_evidence - 1;
    }
    // Stored only when it moved: with evidence off the array is never touched.
    if (new_evidence != old_evidence) block.set_evidence(i, new_evidence);
    ++work.voxels_updated;
    // The distance field listens: its obstacles are what changes, judged
    // as it judges them, from the states kept.
    if (classifier_.obstacle(old_state, old_evidence) !=
        classifier_.obstacle(block.state(i), new_evidence)) {
      work.state_changes.push_back(static_cast<uint16_t>(i));
    }
  }

  const DepthFrame& frame_;
  const std::vector<float> scale_;
  const PinholeCamera& camera_;
  const Eigen::Isometry3d camera_from_world_;
  const float voxel_size_;
  const float truncation_;
  const float max_weight_;
  const VoxelClassifier classifier_;
  const uint8_t evidence_cap_;
  const bool carving_;
  const float fx_ = static_cast<float>(camera_.fx);
  const float fy_ = static_cast<float>(camera_.fy);
  const float cx_ = static_cast<float>(camera_.cx);
  const float cy_ = static_cast<float>(camera_.cy);
  const float min_range_ = static_cast<float>(camera_.min_range_m);
  const float max_range_ = static_cast<float>(camera_.max_range_m);
  const VoxelGrid& grid_;
};

// Sets, in the work of each block, the bits of the voxels that hold a point
// the frame measured (a return within range).
void mark_measured_points(const DepthFrame& frame, const VoxelGrid& grid,
                          std::vector<BlockWork>& work) {
  if (work.empty()) return;
  // The candidate blocks' bounding box indexes a table of their work slots.
  BlockIndex first = work.front().index;
  BlockIndex last = first;
  for (const auto& item : work) {
    first = first.cwiseMin(item.index);
    last = last.cwiseMax(item.index);
  }
  const BlockIndex extent = last - first + BlockIndex::Ones();
  std::vector<int> slot_of(static_cast<std::size_t>(extent.prod()), -1);
  const auto table_index = [&](const BlockIndex& block) {
    const BlockIndex local = block - first;
    return (static_cast<std::size_t>(local.z()) * extent.y() + local.y()) * extent.x() + local.x();
  };
  for (std::size_t i = 0; i < work.size(); ++i) {
    slot_of[table_index(work[i].index)] = static_cast<int>(i);
    work[i].measured.assign(kBlockVoxels / 64, 0);
  }
  const auto& camera = frame.camera;
  const PixelRays rays(camera);
  const Eigen::Matrix3d rotation = frame.world_from_camera.rotation();
  const Eigen::Vector3d translation = frame.world_from_camera.translation();
#pragma omp parallel for schedule(static)
  for (int v = 0; v < camera.height; ++v) {
    for (int u = 0; u < camera.width; ++u) {
      const float depth = frame.depth_m[static_cast<std::size_t>(v) * camera.width + u];
      if (!(depth >= camera.min_range_m && depth <= camera.max_range_m)) continue;
      const Eigen::Vector3d point =
          rotation * Eigen::Vector3d(rays.x[u] * depth, rays.y[v] * depth, depth) + translation;
      const VoxelIndex voxel = grid.voxel_of(point);
      const BlockIndex block = VoxelGrid::block_of(voxel);
      if ((block.array() < first.array()).any() || (block.array() > last.array()).any()) continue;
      const int slot = slot_of[table_index(block)];
      if (slot < 0) continue;
      const int linear = VoxelGrid::linear_in_block(voxel);
      std::atomic_ref<uint64_t>(work[slot].measured[linear >> 6])
          .fetch_or(uint64_t{1} << (linear & 63), std::memory_order_relaxed);
    }
  }
}

}  // namespace

TsdfIntegrator::ViewBox TsdfIntegrator::view_box(const DepthFrame& frame, const TsdfLayer& layer) {
  const double far = frame.camera.max_range_m + layer.truncation_m();
  const auto& camera = frame.camera;
  ViewBox box{frame.world_from_camera.translation(), frame.world_from_camera.translation()};
  for (const double u : {0.0, static_cast<double>(camera.width)}) {
    for (const double v : {0.0, static_cast<double>(camera.height)}) {
      const Eigen::Vector3d corner =
          frame.world_from_camera * Eigen::Vector3d((u - camera.cx) / camera.fx * far,
                                                    (v - camera.cy) / camera.fy * far, far);
      box.low = box.low.cwiseMin(corner);
      box.high = box.high.cwiseMax(corner);
    }
  }
  return box;
}

double TsdfIntegrator::view_box_blocks(const DepthFrame& frame, const TsdfLayer& layer) {
  const ViewBox box = view_box(frame, layer);
  const double block_size = layer.grid().block_size();
  const Eigen::Array3d first = (box.low / block_size).array().floor();
  const Eigen::Array3d last = (box.high / block_size).array().floor();
  return (last - first + 1.0).prod();
}

std::size_t TsdfIntegrator::blocks_new_to(const DepthFrame& frame, const TsdfLayer& layer) {
  std::size_t count = 0;
  for (const BlockIndex& index : frustum_blocks(frame, layer))
    count += layer.block(index) == nullptr;
  return count;
}

std::vector<BlockIndex> TsdfIntegrator::frustum_blocks(const DepthFrame& frame,
                                                       const TsdfLayer& layer) {
  const double far = frame.camera.max_range_m + layer.truncation_m();
  const Frustum frustum = make_frustum(frame.camera, far);
  const auto [low, high] = view_box(frame, layer);
  const double block_size = layer.grid().block_size();
  const double radius = block_size * std::sqrt(3.0) / 2.0;
  const BlockIndex first = VoxelGrid::block_of(layer.grid().voxel_of(low));
  const BlockIndex last = VoxelGrid::block_of(layer.grid().voxel_of(high));
  const Eigen::Isometry3d camera_from_world = frame.world_from_camera.inverse();
  std::vector<BlockIndex> blocks;
  for (int z = first.z(); z <= last.z(); ++z) {
    for (int y = first.y(); y <= last.y(); ++y) {
      for (int x = first.x(); x <= last.x(); ++x) {
        const Eigen::Vector3d centre =
            (Eigen::Vector3d(x, y, z) + Eigen::Vector3d::Constant(0.5)) * block_size;
        if (frustum.meets_sphere(camera_from_world * centre, radius)) blocks.emplace_back(x, y, z);
      }
    }
  }
  return blocks;
}

IntegrationResult TsdfIntegrator::integrate(const DepthFrame& frame, TsdfLayer& layer) const {
  const auto candidates = frustum_blocks(frame, layer);
  std::vector<BlockWork> work(candidates.size());
  for (std::size_t i = 0; i < candidates.size(); ++i) {
    work[i].index = candidates[i];
    work[i].existing = layer.block(candidates[i]);
  }
  if (layer.classifier().held_evidence > 0) mark_measured_points(frame, layer.grid(), work);
  const BlockUpdater updater(frame, layer);
#pragma omp parallel for schedule(dynamic, 4)
  for (std::size_t i = 0; i < work.size(); ++i) updater.update(work[i]);

  IntegrationResult result;
  for (auto& item : work) {
    if (item.voxels_updated == 0) continue;
    result.voxels_updated += item.voxels_updated;
    result.updated_blocks.push_back(item.index);
    if (item.fresh) {
      result.new_blocks.push_back(item.index);
      layer.insert(item.index, std::move(item.fresh));
    }
    const VoxelIndex first = VoxelGrid::first_voxel_of(item.index);
    for (const uint16_t linear : item.state_changes) {
      result.state_changes.push_back(first + VoxelGrid::local_of(linear));
    }
  }
  return result;
}

}  // namespace ipp::map
