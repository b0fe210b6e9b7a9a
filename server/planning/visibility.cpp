#include "visibility.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <limits>
#include <numbers>

namespace ipp::planning {
namespace {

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
    return tsdf_.sample_in(*block_, map::VoxelGrid::linear_in_block(voxel));
  }

 private:
  const map::TsdfLayer& tsdf_;
  map::BlockIndex block_index_ = map::BlockIndex::Zero();
  const map::TsdfBlock* block_ = nullptr;
  bool valid_ = false;
};

// The azimuth of (x, y) as a fraction of the full turn, in [0, 1), with
// atan from the polynomial of Abramowitz & Stegun 4.4.49 (error below 1e-5
// rad): the binning into sections needs no more, and the many voxels of a
// view make atan2 itself a large share of a gain evaluation.
double pseudo_azimuth(double x, double y) {
  const double ax = std::abs(x);
  const double ay = std::abs(y);
  if (ax == 0.0 && ay == 0.0) return 0.0;
  const double t = std::min(ax, ay) / std::max(ax, ay);
  const double t2 = t * t;
  const double atan_t =
      t * (0.9998660 + t2 * (-0.3302995 + t2 * (0.1801410 + t2 * (-0.0851330 + t2 * 0.0208351))));
  double a = atan_t / (2.0 * std::numbers::pi);  // angle to the nearer axis
  if (ay > ax) a = 0.25 - a;
  if (x < 0) a = 0.5 - a;
  if (y < 0) a = 1.0 - a;
  return a >= 1.0 ? 0.0 : a;
}

// Voxel index range whose centres lie in [min, max], clamped so that an
// unbounded target cannot overflow.
map::VoxelIndex clamped_index(const Eigen::Vector3d& scaled) {
  constexpr double kLimit = 1 << 28;
  return scaled.cwiseMax(-kLimit).cwiseMin(kLimit).cast<int>();
}
map::VoxelIndex first_voxel_within(const Eigen::Vector3d& min, double voxel) {
  return clamped_index((min / voxel - Eigen::Vector3d::Constant(0.5)).array().ceil());
}
map::VoxelIndex last_voxel_within(const Eigen::Vector3d& max, double voxel) {
  return clamped_index((max / voxel - Eigen::Vector3d::Constant(0.5)).array().floor());
}

}  // namespace

// Marks voxels of a cube around the viewpoint already reported, so that each
// is reported once without sorting.
class VisibilityCaster::Visited {
 public:
  Visited(const map::VoxelIndex& centre, int radius)
      : origin_(centre - map::VoxelIndex::Constant(radius)),
        side_(2 * radius + 1),
        bits_((static_cast<std::size_t>(side_) * side_ * side_ + 63) / 64, 0) {}

  // True the first time a voxel is offered.
  bool first_visit(const map::VoxelIndex& voxel) {
    const map::VoxelIndex local = voxel - origin_;
    if ((local.array() < 0).any() || (local.array() >= side_).any()) return false;
    const std::size_t bit =
        (static_cast<std::size_t>(local.z()) * side_ + local.y()) * side_ + local.x();
    uint64_t& word = bits_[bit / 64];
    const uint64_t mask = uint64_t{1} << (bit % 64);
    if (word & mask) return false;
    word |= mask;
    return true;
  }

 private:
  map::VoxelIndex origin_;
  int side_;
  std::vector<uint64_t> bits_;
};

VisibilityCaster::VisibilityCaster(const map::TsdfLayer& tsdf, const ViewConfig& config)
    : tsdf_(tsdf),
      config_(config),
      target_first_(first_voxel_within(config.target_min, tsdf.grid().voxel_size())),
      target_last_(last_voxel_within(config.target_max, tsdf.grid().voxel_size())) {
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
                              double start_m, Visited& visited, std::vector<VisibleVoxel>& found,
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
  double t = start_m;
  while (t <= config_.range_m) {
    ++*voxel_steps;
    bool inside = true;
    for (int axis = 0; axis < 3; ++axis) {
      const bool below = current[axis] < target_first_[axis];
      const bool above = current[axis] > target_last_[axis];
      // Outside the box and moving away from it: the ray cannot come back.
      if ((below && step[axis] <= 0) || (above && step[axis] >= 0)) return t;
      inside = inside && !below && !above;
    }
    const map::VoxelSample sample = cursor.sample(current);
    if (inside && visited.first_visit(current)) {
      const Eigen::Vector3d offset = tsdf_.grid().centre_of(current) - origin;
      const int section =
          std::min(config_.yaw_sections - 1,
                   static_cast<int>(pseudo_azimuth(offset.x(), offset.y()) * config_.yaw_sections));
      found.push_back({current, sample, static_cast<float>(offset.norm()), section});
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

std::vector<VisibleVoxel> VisibilityCaster::cast(const Eigen::Vector3d& viewpoint, CastMode mode,
                                                 std::size_t* voxel_steps) const {
  std::vector<VisibleVoxel> found;
  Visited visited(tsdf_.grid().voxel_of(viewpoint),
                  static_cast<int>(std::ceil(config_.range_m / tsdf_.grid().voxel_size())) + 2);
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
        walk(viewpoint, direction(a, e), 0.0, visited, found, voxel_steps);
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
            // Where this level's coarser neighbours are one voxel apart, so
            // that near space is still seen whole. The paper waits until
            // they are f_sub voxels apart: with f_sub = 3 that thinned near
            // space like far space and explored the maze markedly slower.
            start = config_.range_m / ((1 << (level + 1)) * config_.subsampling);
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
              walk(viewpoint, direction(a, e), start, visited, found, voxel_steps);
        }
      }
    }
  }
  return found;
}

}  // namespace ipp::planning
