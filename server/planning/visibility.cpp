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
// is reported once without sorting; the bits live in the caller's buffers.
class VisibilityCaster::Visited {
 public:
  Visited(const map::VoxelIndex& centre, int radius, std::vector<uint64_t>& bits)
      : origin_(centre - map::VoxelIndex::Constant(radius)), side_(2 * radius + 1), bits_(bits) {
    bits_.assign((static_cast<std::size_t>(side_) * side_ * side_ + 63) / 64, 0);
  }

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
  std::vector<uint64_t>& bits_;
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
  const int levels = std::max(
      0, static_cast<int>(std::floor(
             std::log2(config.range_m / (config.subsampling * tsdf.grid().voxel_size())))));
  const int unit = 1 << levels;
  azimuth_steps_ =
      std::max(unit, static_cast<int>(std::ceil(2.0 * std::numbers::pi / spacing / unit)) * unit);
  elevation_steps_ = static_cast<int>(std::ceil(config.vertical_fov_rad / spacing)) + 1;
  const double elevation_spacing =
      elevation_steps_ > 1 ? config.vertical_fov_rad / (elevation_steps_ - 1) : 0.0;
  rays_.reserve(static_cast<std::size_t>(azimuth_steps_) * elevation_steps_);
  const double voxel = tsdf.grid().voxel_size();
  const double section_width = 2.0 * std::numbers::pi / config.yaw_sections;
  // The centre of a voxel the ray enters lies within half a voxel's
  // horizontal diagonal of the entry point, seen from the viewpoint at an
  // angle below asin(reach / horizontal distance); the margin covers
  // rounding and pseudo_azimuth's error.
  const double lateral_reach = std::numbers::sqrt2 / 2.0 * voxel;
  constexpr double kAngleMargin = 1e-4;
  for (int e = 0; e < elevation_steps_; ++e) {
    const double elevation = -config.vertical_fov_rad / 2.0 + e * elevation_spacing;
    for (int a = 0; a < azimuth_steps_; ++a) {
      const double azimuth = 2.0 * std::numbers::pi * a / azimuth_steps_;
      Ray ray;
      ray.direction = {std::cos(elevation) * std::cos(azimuth),
                       std::cos(elevation) * std::sin(azimuth), std::sin(elevation)};
      for (int axis = 0; axis < 3; ++axis) {
        const double d = ray.direction[axis];
        ray.step[axis] = d > 0 ? 1 : (d < 0 ? -1 : 0);
        ray.t_delta[axis] = d != 0 ? voxel / std::abs(d) : std::numeric_limits<double>::infinity();
      }
      ray.section = std::min(config.yaw_sections - 1, static_cast<int>(azimuth / section_width));
      const double to_edge = std::min(azimuth - ray.section * section_width,
                                      (ray.section + 1) * section_width - azimuth) -
                             kAngleMargin;
      // A margin of a quarter turn or more holds once the entry point is
      // farther out horizontally than the reach.
      const double horizontal =
          std::cos(elevation) * std::sin(std::min(to_edge, std::numbers::pi / 2.0));
      ray.whole_section_from_m = to_edge > 0.0 && horizontal > 0.0
                                     ? lateral_reach / horizontal
                                     : std::numeric_limits<double>::infinity();
      rays_.push_back(ray);
    }
  }
  schedule_ = iterative_schedule(levels);
}

// Coarse to fine, each level in two halves, so that the rays' density
// doubles rather than quadruples at each start. A level m ray has indices
// that are multiples of 2^m (not both of 2^(m+1)). The first half adds the
// centres of the squares of the coarser rays: the rays then form a square
// grid turned by 45 degrees with neighbours 2^m sqrt(2) apart, and these start
// where the square's corners, 2^(m+1) apart, have spread one voxel apart. The
// second half completes the square grid of side 2^m, from where the turned
// grid has spread one voxel apart, sqrt(2) times further out. The first and
// last rows (the field of view's edges) refine along their row only, with
// the first half. One voxel, not f_sub voxels as in the paper: with f_sub = 3
// that thinned near space like far space and explored the maze markedly
// slower.
std::vector<VisibilityCaster::ScheduledRay> VisibilityCaster::iterative_schedule(int levels) const {
  const int top = elevation_steps_ - 1;
  const auto level_of_azimuth = [&](int a) {
    return a == 0 ? levels : std::min(levels, std::countr_zero(static_cast<unsigned>(a)));
  };
  const auto level_of_elevation = [&](int e) {
    return e == 0 || e == top ? levels
                              : std::min(levels, std::countr_zero(static_cast<unsigned>(e)));
  };
  const auto ray = [&](int a, int e) {
    return std::clamp(e, 0, top) * azimuth_steps_ + (a + azimuth_steps_) % azimuth_steps_;
  };
  // Rays d index steps apart are one voxel apart at range / (d f_sub).
  const double one_voxel_apart_at_unit = config_.range_m / config_.subsampling;
  std::vector<std::pair<int, ScheduledRay>> staged;  // (stage, ray)
  for (int e = 0; e <= top; ++e) {
    for (int a = 0; a < azimuth_steps_; ++a) {
      const int level_a = level_of_azimuth(a);
      const int level_e = level_of_elevation(e);
      const int m = std::min(level_a, level_e);
      ScheduledRay scheduled{ray(a, e), 0.0, {-1, -1, -1, -1}};
      if (m == levels) {
        staged.emplace_back(0, scheduled);
        continue;
      }
      const int d = 1 << m;
      const double corners_apart = one_voxel_apart_at_unit / (2 * d);
      const int first_half = 2 * (levels - m) - 1;
      if (e == 0 || e == top) {
        scheduled.start_m = corners_apart;
        scheduled.neighbours = {ray(a - d, e), ray(a + d, e), -1, -1};
        staged.emplace_back(first_half, scheduled);
      } else if (level_a == level_e) {
        scheduled.start_m = corners_apart;
        scheduled.neighbours = {ray(a - d, e - d), ray(a + d, e - d), ray(a - d, e + d),
                                ray(a + d, e + d)};
        staged.emplace_back(first_half, scheduled);
      } else {
        scheduled.start_m = corners_apart * std::numbers::sqrt2;
        scheduled.neighbours = {ray(a - d, e), ray(a + d, e), ray(a, e - d), ray(a, e + d)};
        staged.emplace_back(first_half + 1, scheduled);
      }
    }
  }
  std::stable_sort(staged.begin(), staged.end(),
                   [](const auto& x, const auto& y) { return x.first < y.first; });
  std::vector<ScheduledRay> schedule;
  schedule.reserve(staged.size());
  for (const auto& [stage, scheduled] : staged) schedule.push_back(scheduled);
  return schedule;
}

double VisibilityCaster::walk(const Eigen::Vector3d& origin, int ray_index, double start_m,
                              Visited& visited, std::vector<VisibleVoxel>& found,
                              std::size_t* voxel_steps) const {
  // Amanatides-Woo traversal from the start point to the range.
  const Ray& ray = rays_[ray_index];
  const double voxel = tsdf_.grid().voxel_size();
  const Eigen::Vector3d start = origin + ray.direction * start_m;
  map::VoxelIndex current = tsdf_.grid().voxel_of(start);
  Eigen::Vector3d t_max;
  for (int axis = 0; axis < 3; ++axis) {
    const double d = ray.direction[axis];
    const double boundary = (current[axis] + (d > 0 ? 1 : 0)) * voxel;
    t_max[axis] =
        d != 0 ? start_m + (boundary - start[axis]) / d : std::numeric_limits<double>::infinity();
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
      if ((below && ray.step[axis] <= 0) || (above && ray.step[axis] >= 0)) return t;
      inside = inside && !below && !above;
    }
    const map::VoxelSample sample = cursor.sample(current);
    if (inside && visited.first_visit(current)) {
      const Eigen::Vector3d offset = tsdf_.grid().centre_of(current) - origin;
      const int section = t >= ray.whole_section_from_m
                              ? ray.section
                              : std::min(config_.yaw_sections - 1,
                                         static_cast<int>(pseudo_azimuth(offset.x(), offset.y()) *
                                                          config_.yaw_sections));
      found.push_back({current, sample, static_cast<float>(offset.norm()), section});
    }
    if (sample.state == map::VoxelState::kOccupied) return t;
    int axis = 0;
    if (t_max.y() < t_max[axis]) axis = 1;
    if (t_max.z() < t_max[axis]) axis = 2;
    t = t_max[axis];
    t_max[axis] += ray.t_delta[axis];
    current[axis] += ray.step[axis];
  }
  return config_.range_m;
}

const std::vector<VisibleVoxel>& VisibilityCaster::cast(const Eigen::Vector3d& viewpoint,
                                                        CastMode mode, Buffers& buffers,
                                                        std::size_t* voxel_steps) const {
  std::vector<VisibleVoxel>& found = buffers.found;
  found.clear();
  Visited visited(tsdf_.grid().voxel_of(viewpoint),
                  static_cast<int>(std::ceil(config_.range_m / tsdf_.grid().voxel_size())) + 2,
                  buffers.visited);
  std::size_t ignored_steps = 0;
  if (voxel_steps == nullptr) voxel_steps = &ignored_steps;
  if (mode == CastMode::kDense) {
    for (int ray = 0; ray < ray_count(); ++ray) {
      walk(viewpoint, ray, 0.0, visited, found, voxel_steps);
    }
    return found;
  }
  std::vector<double>& blocked = buffers.blocked;
  blocked.assign(rays_.size(), config_.range_m);
  for (const auto& scheduled : schedule_) {
    double start = scheduled.start_m;
    if (scheduled.neighbours[0] >= 0) {
      // Blocked before its start only if all the rays around it are.
      double all_blocked = 0.0;
      double first_blocked = config_.range_m;
      for (const int neighbour : scheduled.neighbours) {
        if (neighbour < 0) break;
        all_blocked = std::max(all_blocked, blocked[neighbour]);
        first_blocked = std::min(first_blocked, blocked[neighbour]);
      }
      if (all_blocked < start) {
        blocked[scheduled.ray] = all_blocked;
        continue;
      }
      // A surface that stopped a neighbour may cross this ray before its
      // start: begin just before it so as not to look through it.
      start = std::max(0.0, std::min(start, first_blocked - tsdf_.grid().voxel_size()));
    }
    blocked[scheduled.ray] = walk(viewpoint, scheduled.ray, start, visited, found, voxel_steps);
  }
  return found;
}

}  // namespace ipp::planning
