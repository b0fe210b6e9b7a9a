#include "visibility.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <limits>
#include <numbers>

namespace ipp::planning {
namespace {

uint64_t pack(const map::VoxelIndex& v) {
  constexpr uint64_t kMask = (1u << 21) - 1;
  return (static_cast<uint64_t>(v.x() & kMask) << 42) |
         (static_cast<uint64_t>(v.y() & kMask) << 21) | static_cast<uint64_t>(v.z() & kMask);
}

// Finds voxels of one layer along a ray, remembering the last block.
class BlockCursor {
 public:
  explicit BlockCursor(const map::TsdfLayer& tsdf) : tsdf_(tsdf) {}

  map::VoxelSample sample(const map::VoxelIndex& voxel) {
    const map::BlockIndex block = map::VoxelGrid::block_of(voxel);
    if (!valid_ || block != block_index_) {
      block_index_ = block;
      block_ = tsdf_.block(block);
      valid_ = true;
    }
    if (block_ == nullptr) return {};
    const int i = map::VoxelGrid::linear_in_block(voxel);
    const float distance = block_->distance(i);
    const float weight = block_->weight(i);
    return {
        map::classify(distance, weight, static_cast<float>(tsdf_.config().unknown_weight_epsilon),
                      static_cast<float>(tsdf_.grid().voxel_size())),
        distance, weight};
  }

 private:
  const map::TsdfLayer& tsdf_;
  map::BlockIndex block_index_ = map::BlockIndex::Zero();
  const map::TsdfBlock* block_ = nullptr;
  bool valid_ = false;
};

}  // namespace

VisibilityCaster::VisibilityCaster(const map::TsdfLayer& tsdf, const ViewConfig& config)
    : tsdf_(tsdf), config_(config) {
  // Angular spacing so that neighbouring rays are f_sub voxels apart at the
  // full range.
  const double spacing = config.subsampling * tsdf.grid().voxel_size() / config.range_m;
  // Powers of two make every level's grid a subgrid of the next finer one.
  levels_ = std::max(0, static_cast<int>(std::floor(std::log2(
                            config.range_m / (config.subsampling * tsdf.grid().voxel_size())))));
  const int unit = 1 << levels_;
  azimuth_steps_ =
      std::max(unit, static_cast<int>(std::ceil(2.0 * std::numbers::pi / spacing / unit)) * unit);
  elevation_steps_ = static_cast<int>(std::ceil(config.vertical_fov_rad / spacing)) + 1;
}

double VisibilityCaster::walk(const Eigen::Vector3d& origin, const Eigen::Vector3d& direction,
                              double start_m, std::vector<std::vector<VisibleVoxel>>& sections,
                              std::size_t* voxel_steps) const {
  // Amanatides-Woo traversal from the start point to the range.
  const double voxel = tsdf_.grid().voxel_size();
  const Eigen::Vector3d start = origin + direction * start_m;
  map::VoxelIndex current = tsdf_.grid().voxel_of(start);
  Eigen::Vector3i step;
  Eigen::Vector3d t_max;
  Eigen::Vector3d t_delta;
  for (int axis = 0; axis < 3; ++axis) {
    const double d = direction[axis];
    step[axis] = d > 0 ? 1 : (d < 0 ? -1 : 0);
    const double boundary = (current[axis] + (d > 0 ? 1 : 0)) * voxel;
    t_max[axis] =
        d != 0 ? start_m + (boundary - start[axis]) / d : std::numeric_limits<double>::infinity();
    t_delta[axis] = d != 0 ? voxel / std::abs(d) : std::numeric_limits<double>::infinity();
  }
  BlockCursor cursor(tsdf_);
  const double section_width = 2.0 * std::numbers::pi / config_.yaw_sections;
  double t = start_m;
  while (t <= config_.range_m) {
    ++*voxel_steps;
    const map::VoxelSample sample = cursor.sample(current);
    const Eigen::Vector3d centre = tsdf_.grid().centre_of(current);
    if ((centre.array() >= config_.target_min.array()).all() &&
        (centre.array() <= config_.target_max.array()).all()) {
      const Eigen::Vector3d offset = centre - origin;
      double azimuth = std::atan2(offset.y(), offset.x());
      if (azimuth < 0) azimuth += 2.0 * std::numbers::pi;
      const int section =
          std::min(config_.yaw_sections - 1, static_cast<int>(azimuth / section_width));
      sections[section].push_back({current, static_cast<float>(offset.norm())});
    }
    if (sample.state == map::VoxelState::kOccupied) return t;
    int axis = 0;
    if (t_max.y() < t_max[axis]) axis = 1;
    if (t_max.z() < t_max[axis]) axis = 2;
    t = t_max[axis];
    t_max[axis] += t_delta[axis];
    current[axis] += step[axis];
  }
  return config_.range_m;
}

std::vector<std::vector<VisibleVoxel>> VisibilityCaster::cast(const Eigen::Vector3d& viewpoint,
                                                              CastMode mode,
                                                              std::size_t* voxel_steps) const {
  std::vector<std::vector<VisibleVoxel>> sections(config_.yaw_sections);
  std::size_t ignored_steps = 0;
  if (voxel_steps == nullptr) voxel_steps = &ignored_steps;
  const double elevation_spacing =
      elevation_steps_ > 1 ? config_.vertical_fov_rad / (elevation_steps_ - 1) : 0.0;
  const auto direction = [&](int a, int e) {
    const double azimuth = 2.0 * std::numbers::pi * a / azimuth_steps_;
    const double elevation = -config_.vertical_fov_rad / 2.0 + e * elevation_spacing;
    return Eigen::Vector3d(std::cos(elevation) * std::cos(azimuth),
                           std::cos(elevation) * std::sin(azimuth), std::sin(elevation));
  };
  if (mode == CastMode::kDense) {
    for (int e = 0; e < elevation_steps_; ++e) {
      for (int a = 0; a < azimuth_steps_; ++a) {
        walk(viewpoint, direction(a, e), 0.0, sections, voxel_steps);
      }
    }
  } else {
    // Coarse to fine: a ray of level l (its indices multiples of 2^l) starts
    // at range / 2^(l+1), where the rays of level l+1 are one spacing apart.
    std::vector<double> blocked(static_cast<std::size_t>(azimuth_steps_) * elevation_steps_,
                                config_.range_m);
    const auto level_of = [&](int a, int e) {
      const int la =
          a == 0 ? levels_ : std::min(levels_, std::countr_zero(static_cast<unsigned>(a)));
      const int le =
          e == 0 ? levels_ : std::min(levels_, std::countr_zero(static_cast<unsigned>(e)));
      return std::min(la, le);
    };
    for (int level = levels_; level >= 0; --level) {
      const int stride = 1 << level;
      for (int e = 0; e < elevation_steps_; e += stride) {
        for (int a = 0; a < azimuth_steps_; a += stride) {
          if (level_of(a, e) != level) continue;
          double start = 0.0;
          if (level < levels_) {
            start = config_.range_m / (1 << (level + 1));
            // The coarser rays around this one: it is blocked before its
            // start only if all of them are.
            const int coarse = stride * 2;
            const int pa = (a / coarse) * coarse;
            const int pe = (e / coarse) * coarse;
            double parent_blocked = 0.0;
            double first_blocked = config_.range_m;
            for (const int da : {0, coarse}) {
              for (const int de : {0, coarse}) {
                const int na = (pa + da) % azimuth_steps_;
                const int ne = std::min(pe + de, (elevation_steps_ - 1) / coarse * coarse);
                const double b = blocked[static_cast<std::size_t>(ne) * azimuth_steps_ + na];
                parent_blocked = std::max(parent_blocked, b);
                first_blocked = std::min(first_blocked, b);
              }
            }
            if (parent_blocked < start) {
              blocked[static_cast<std::size_t>(e) * azimuth_steps_ + a] = parent_blocked;
              continue;
            }
            // A surface that stopped a neighbour may cross this ray before its
            // start: begin just before it so as not to look through it.
            start = std::max(0.0, std::min(start, first_blocked - tsdf_.grid().voxel_size()));
          }
          blocked[static_cast<std::size_t>(e) * azimuth_steps_ + a] =
              walk(viewpoint, direction(a, e), start, sections, voxel_steps);
        }
      }
    }
  }
  // Each voxel counts once per viewpoint.
  for (auto& section : sections) {
    std::sort(section.begin(), section.end(), [](const VisibleVoxel& a, const VisibleVoxel& b) {
      return pack(a.index) < pack(b.index);
    });
    section.erase(std::unique(section.begin(), section.end(),
                              [](const VisibleVoxel& a, const VisibleVoxel& b) {
                                return a.index == b.index;
                              }),
                  section.end());
  }
  return sections;
}

}  // namespace ipp::planning
