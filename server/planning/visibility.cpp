#include "visibility.h"

#include "farthest_point_directions.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <tuple>

namespace ipp::planning {
namespace {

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

// A voxel index in the first three lanes, and `fourth` in the last.
Eigen::Array4i in_lanes(const map::VoxelIndex& index, int fourth = 0) {
  return {index.x(), index.y(), index.z(), fourth};
}

// Neighbouring rays stopped within this many voxels of each other are taken
// to have met one surface.
constexpr double kSurfaceStepVoxels = 2.0;

// The closest spacing of the ray sequence, as a share of f_sub voxels seen
// at the full range (see the constructor).
constexpr double kSpacingAtRange = 0.674;

}  // namespace

// The blocks of the cube a cast's rays stay in, each looked up in the
// layer's hash map once per cast rather than every time a ray enters it.
class VisibilityCaster::BlockWindow {
 public:
  BlockWindow(const map::TsdfLayer& tsdf, const map::VoxelIndex& first_voxel,
              const map::VoxelIndex& last_voxel, std::vector<BlockSlot>& slots)
      : tsdf_(tsdf),
        first_(map::VoxelGrid::block_of(first_voxel)),
        side_((map::VoxelGrid::block_of(last_voxel) - first_).maxCoeff() + 1),
        slots_(slots) {
    slots_.assign(static_cast<std::size_t>(side_) * side_ * side_, BlockSlot{});
  }

  const map::TsdfBlock* block(const map::BlockIndex& index) {
    const map::BlockIndex local = index - first_;
    BlockSlot& slot =
        slots_[(static_cast<std::size_t>(local.z()) * side_ + local.y()) * side_ + local.x()];
    if (!slot.looked_up) slot = {tsdf_.block(index), true};
    return slot.block;
  }

 private:
  const map::TsdfLayer& tsdf_;
  map::BlockIndex first_;
  int side_;
  std::vector<BlockSlot>& slots_;
};

// Follows a ray's voxel through the blocks one step at a time; kept from ray
// to ray of a cast, whose rays mostly start in the block the one before
// started in.
class VisibilityCaster::BlockCursor {
 public:
  explicit BlockCursor(BlockWindow& window) : window_(&window) {}

  void enter(const map::VoxelIndex& voxel) {
    const map::BlockIndex block = map::VoxelGrid::block_of(voxel);
    if (!valid_ || block != block_index_) {
      block_index_ = block;
      block_ = window_->block(block);
      valid_ = true;
    }
    const map::VoxelIndex local = voxel - map::VoxelGrid::first_voxel_of(block);
    local_ = in_lanes(local);
  }
  // Moves by one voxel along an axis.
  void move(const Lanes& step) {
    local_ += step;
    if (((local_ < 0) || (local_ >= map::kBlockSide)).any()) {
      local_ -= step * map::kBlockSide;
      block_index_ += step.head<3>().matrix();
      block_ = window_->block(block_index_);
    }
  }
  map::VoxelSample sample() const {
    if (block_ == nullptr) return {};
    const int i = local_.x() + map::kBlockSide * (local_.y() + map::kBlockSide * local_.z());
    const map::VoxelState state = block_->state(i);
    if (state != map::VoxelState::kOccupied) return {state, 0.0f, 0.0f};
    return {state, block_->distance(i), block_->weight(i)};
  }

 private:
  BlockWindow* window_;
  map::BlockIndex block_index_ = map::BlockIndex::Zero();
  Lanes local_ = Lanes::Zero();
  const map::TsdfBlock* block_ = nullptr;
  bool valid_ = false;
};

// Marks voxels of a cube around the viewpoint already reported, so that each
// is reported once without sorting; the bits live in the caller's buffers.
class VisibilityCaster::Visited {
 public:
  Visited(const map::VoxelIndex& centre, int radius, std::vector<uint64_t>& bits)
      : origin_(centre - map::VoxelIndex::Constant(radius)), side_(2 * radius + 1), bits_(bits) {
    bits_.assign((static_cast<std::size_t>(side_) * side_ * side_ + 63) / 64, 0);
  }

  // The bit of a voxel within the range of the viewpoint, and how far it
  // moves with a step along each axis.
  std::size_t bit_of(const map::VoxelIndex& voxel) const {
    const map::VoxelIndex local = voxel - origin_;
    return (static_cast<std::size_t>(local.z()) * side_ + local.y()) * side_ + local.x();
  }
  std::ptrdiff_t stride(int axis) const {
    return axis == 0 ? 1 : (axis == 1 ? side_ : std::ptrdiff_t{side_} * side_);
  }
  // True the first time a bit is offered; without a branch (see walk).
  bool first_visit(std::size_t bit) {
    uint64_t& word = bits_[bit / 64];
    const uint64_t mask = uint64_t{1} << (bit % 64);
    const bool first = (word & mask) == 0;
    word |= mask;
    return first;
  }

 private:
  map::VoxelIndex origin_;
  int side_;
  std::vector<uint64_t>& bits_;
};

VisibilityCaster::VisibilityCaster(const map::TsdfLayer& tsdf, const ViewConfig& config)
    : tsdf_(tsdf),
      config_(config),
      target_first_(in_lanes(first_voxel_within(config.target_min, tsdf.grid().voxel_size()),
                             std::numeric_limits<int>::min())),
      target_last_(in_lanes(last_voxel_within(config.target_max, tsdf.grid().voxel_size()),
                            std::numeric_limits<int>::max())),
      cube_radius_(static_cast<int>(std::ceil(config.range_m / tsdf.grid().voxel_size())) + 2),
      // At most one step per voxel boundary crossed along each axis.
      max_ray_steps_(3 * static_cast<std::size_t>(cube_radius_)) {
  const double voxel = tsdf.grid().voxel_size();
  // The rays of the farthest-point sequence, coarse to fine. Each starts
  // where the gap it fills is a voxel wide (below), and the sequence goes on
  // until rays are about f_sub voxels apart at the full range, as the
  // presets' sub-sampling asks: with the closest spacing kSpacingAtRange of
  // that, it holds as many rays as the lattice of rows it replaced (2574 and
  // 2576 at f_sub 3) and finds as many voxels (about 78 and 77 thousand per
  // viewpoint in the planner benchmark's room), the density the presets were
  // tuned with. Never finer than rays that start within the range, which
  // iterative casting would not cast. One voxel near the viewpoint, not
  // f_sub voxels as in the paper: with f_sub = 3 that thinned near space like
  // far space and explored the maze markedly slower.
  const double spacing_at_range = config.subsampling * voxel / config.range_m;
  const double finest_cast = voxel / (std::numbers::sqrt2 * config.range_m);
  const auto sequence = farthest_point_directions(
      config.vertical_fov_rad / 2.0, std::max(kSpacingAtRange * spacing_at_range, finest_cast));
  rays_.reserve(sequence.size());
  const double section_width = 2.0 * std::numbers::pi / config.yaw_sections;
  // The centre of a voxel the ray enters lies within half a voxel's
  // horizontal diagonal of the entry point, seen from the viewpoint at an
  // angle below asin(reach / horizontal distance); the margin covers
  // rounding and pseudo_azimuth's error.
  const double lateral_reach = std::numbers::sqrt2 / 2.0 * voxel;
  constexpr double kAngleMargin = 1e-4;
  for (const SequencedDirection& sequenced : sequence) {
    Ray ray;
    ray.direction = sequenced.direction;
    for (int axis = 0; axis < 3; ++axis) {
      const double d = ray.direction[axis];
      ray.step[axis] = d > 0 ? 1 : (d < 0 ? -1 : 0);
      // Finite along an axis the ray does not move along: the walk adds it
      // times zero there.
      ray.t_delta[axis] = d != 0 ? voxel / std::abs(d) : std::numeric_limits<double>::max();
    }
    double azimuth = std::atan2(ray.direction.y(), ray.direction.x());
    if (azimuth < 0.0) azimuth += 2.0 * std::numbers::pi;
    ray.section = std::min(config.yaw_sections - 1, static_cast<int>(azimuth / section_width));
    const double to_edge = std::min(azimuth - ray.section * section_width,
                                    (ray.section + 1) * section_width - azimuth) -
                           kAngleMargin;
    // A margin of a quarter turn or more holds once the entry point is
    // farther out horizontally than the reach.
    const double horizontal =
        ray.direction.head<2>().norm() * std::sin(std::min(to_edge, std::numbers::pi / 2.0));
    ray.whole_section_from_m = to_edge > 0.0 && horizontal > 0.0
                                   ? lateral_reach / horizontal
                                   : std::numeric_limits<double>::infinity();
    // A ray added at spacing rho lies in a gap between the rays before it
    // about sqrt(2) rho wide (as the centre of a square of rays), or, within
    // half its spacing of the upper or lower border of the field of view,
    // between rays along the border up to 2 rho apart; it starts where that
    // gap is a voxel wide.
    const double to_border = config.vertical_fov_rad / 2.0 -
                             std::abs(std::asin(std::clamp(ray.direction.z(), -1.0, 1.0)));
    const double gap_rad = (to_border < sequenced.spacing_rad / 2.0 ? 2.0 : std::numbers::sqrt2) *
                           sequenced.spacing_rad;
    ray.start_m = sequenced.neighbours[0] < 0 ? 0.0 : voxel / gap_rad;
    ray.neighbours = sequenced.neighbours;
    rays_.push_back(ray);
  }
  // Dense casting sweeps the rays row by row as well, one ray spacing high.
  const auto sweep_key = [&](int r) {
    const Eigen::Vector3d& d = rays_[r].direction;
    return std::make_tuple(
        static_cast<int>(
            std::floor((std::asin(d.z()) + config.vertical_fov_rad / 2.0) / spacing_at_range)),
        std::atan2(d.y(), d.x()), r);
  };
  dense_order_.resize(rays_.size());
  for (int r = 0; r < ray_count(); ++r) dense_order_[r] = r;
  std::sort(dense_order_.begin(), dense_order_.end(),
            [&](int a, int b) { return sweep_key(a) < sweep_key(b); });
}

// Inlined into both callers, so that neither mode's walk is compiled knowing
// less of its surroundings than the other's.
template <CastMode kMode>
[[gnu::always_inline]] inline double VisibilityCaster::walk(const Eigen::Vector3d& origin,
                                                            int ray_index, double start_m,
                                                            Visited& visited, BlockCursor& cursor,
                                                            std::vector<VisibleVoxel>& found,
                                                            std::size_t& found_count,
                                                            std::size_t& voxel_steps) const {
  // Amanatides-Woo traversal from the start point to the range. The voxel,
  // its centre and its block move by whole vectors: storing one coordinate
  // and then loading all three (to record the voxel) stalls the store
  // forwarding at every step.
  const Ray& ray = rays_[ray_index];
  const double voxel = tsdf_.grid().voxel_size();
  const Eigen::Vector3d start = origin + ray.direction * start_m;
  const map::VoxelIndex first = tsdf_.grid().voxel_of(start);
  Lanes current = in_lanes(first);
  // From the origin to the voxel's centre, and what a step along each axis
  // adds to it and to the voxel.
  Eigen::Array4d offset = Eigen::Array4d::Zero();
  offset.head<3>() = (first.cast<double>().array() + 0.5) * voxel - origin.array();
  std::array<Lanes, 3> index_step;
  std::array<Eigen::Array4d, 3> offset_step;
  Eigen::Vector3d t_max;
  // Along each axis the ray moves along, the index at which it leaves the
  // target (one no voxel has along the others).
  Lanes leaves_at = Lanes::Constant(std::numeric_limits<int>::min());
  std::array<std::ptrdiff_t, 3> bit_step{};
  for (int axis = 0; axis < 3; ++axis) {
    const int step = ray.step[axis];
    const double boundary = (first[axis] + (step > 0 ? 1 : 0)) * voxel;
    t_max[axis] = step != 0 ? start_m + (boundary - start[axis]) / ray.direction[axis]
                            : std::numeric_limits<double>::infinity();
    const bool below = first[axis] < target_first_[axis];
    const bool above = first[axis] > target_last_[axis];
    // Outside the box and moving away from it: the ray cannot come back.
    if ((below && step <= 0) || (above && step >= 0)) return start_m;
    if (step != 0) leaves_at[axis] = step > 0 ? target_last_[axis] + 1 : target_first_[axis] - 1;
    bit_step[axis] = step * visited.stride(axis);
    index_step[axis] = Lanes::Zero();
    index_step[axis][axis] = step;
    offset_step[axis] = Eigen::Array4d::Zero();
    offset_step[axis][axis] = step * voxel;
  }
  // The cursor and the count in locals, which the slots written cannot
  // alias, so that they stay in registers.
  BlockCursor here = cursor;
  here.enter(first);
  std::size_t bit = visited.bit_of(first);
  // Room for a voxel per step.
  if (found.size() < found_count + max_ray_steps_) found.resize(2 * (found_count + max_ray_steps_));
  VisibleVoxel* const slots = found.data();
  std::size_t count = found_count;
  double t = start_m;
  if (t > config_.range_m) return config_.range_m;
  double tx = t_max.x();
  double ty = t_max.y();
  double tz = t_max.z();
  int steps = 0;
  while (true) {
    ++steps;
    const bool inside = ((current >= target_first_) && (current <= target_last_)).all();
    const map::VoxelSample sample = here.sample();
    // Field by field: copying the sample whole would load back, wider, the
    // fields just stored.
    const auto record = [&](VisibleVoxel& slot) {
      slot.index = current.head<3>();
      slot.sample.state = sample.state;
      slot.sample.distance_m = sample.distance_m;
      slot.sample.weight = sample.weight;
      slot.section = t >= ray.whole_section_from_m
                         ? ray.section
                         : std::min(config_.yaw_sections - 1,
                                    static_cast<int>(pseudo_azimuth(offset.x(), offset.y()) *
                                                     config_.yaw_sections));
    };
    if constexpr (kMode == CastMode::kDense) {
      // Most voxels of dense rays were found by the rays before: a branch
      // that is mostly not taken.
      if (inside && visited.first_visit(bit)) record(slots[count++]);
    } else {
      // About every other voxel of an iterative ray is new, which no branch
      // predictor guesses: the slot is written in any case and kept if new.
      record(slots[count]);
      count += static_cast<std::size_t>(visited.first_visit(bit) & inside);
    }
    if (sample.state == map::VoxelState::kOccupied) break;
    // The axis of the nearest boundary, without branches: which one it is
    // changes unpredictably along most rays.
    const bool y_before_x = ty < tx;
    const double t_xy = y_before_x ? ty : tx;
    const bool z_first = tz < t_xy;
    const int axis = z_first ? 2 : static_cast<int>(y_before_x);
    t = z_first ? tz : t_xy;
    if (t > config_.range_m) {
      t = config_.range_m;
      break;
    }
    tx += static_cast<double>(axis == 0) * ray.t_delta.x();
    ty += static_cast<double>(axis == 1) * ray.t_delta.y();
    tz += static_cast<double>(axis == 2) * ray.t_delta.z();
    current += index_step[axis];
    if ((current == leaves_at).any()) break;
    offset += offset_step[axis];
    bit += bit_step[axis];
    here.move(index_step[axis]);
  }
  cursor = here;
  found_count = count;
  voxel_steps += steps;
  return t;
}

void VisibilityCaster::cast_iterative(const Eigen::Vector3d& viewpoint, Visited& visited,
                                      BlockCursor& cursor, std::vector<double>& blocked,
                                      std::vector<VisibleVoxel>& found, std::size_t& found_count,
                                      std::size_t& steps) const {
  const double voxel = tsdf_.grid().voxel_size();
  blocked.assign(rays_.size(), config_.range_m);
  for (int ray = 0; ray < ray_count(); ++ray) {
    const Ray& scheduled = rays_[ray];
    double start = scheduled.start_m;
    if (scheduled.neighbours[0] >= 0) {
      double all_blocked = 0.0;
      double first_blocked = config_.range_m;
      for (const int neighbour : scheduled.neighbours) {
        if (neighbour < 0) break;
        all_blocked = std::max(all_blocked, blocked[neighbour]);
        first_blocked = std::min(first_blocked, blocked[neighbour]);
      }
      // Blocked before its start only if all the rays around it are, by one
      // surface: a step in depth between them is an edge this ray may pass.
      if (all_blocked < start && all_blocked - first_blocked < kSurfaceStepVoxels * voxel) {
        blocked[ray] = all_blocked;
        continue;
      }
      // A surface that stopped a neighbour may cross this ray before its
      // start: begin just before it so as not to look through it.
      start = std::max(0.0, std::min(start, first_blocked - voxel));
    }
    blocked[ray] = walk<CastMode::kIterative>(viewpoint, ray, start, visited, cursor, found,
                                              found_count, steps);
  }
}

std::span<const VisibleVoxel> VisibilityCaster::cast(const Eigen::Vector3d& viewpoint,
                                                     CastMode mode, Buffers& buffers,
                                                     std::size_t* voxel_steps) const {
  std::vector<VisibleVoxel>& found = buffers.found;
  std::size_t found_count = 0;
  const map::VoxelIndex centre = tsdf_.grid().voxel_of(viewpoint);
  Visited visited(centre, cube_radius_, buffers.visited);
  BlockWindow window(tsdf_, centre - map::VoxelIndex::Constant(cube_radius_),
                     centre + map::VoxelIndex::Constant(cube_radius_), buffers.blocks);
  BlockCursor cursor(window);
  std::size_t steps = 0;
  if (mode == CastMode::kDense) {
    for (const int ray : dense_order_) {
      walk<CastMode::kDense>(viewpoint, ray, 0.0, visited, cursor, found, found_count, steps);
    }
  } else {
    cast_iterative(viewpoint, visited, cursor, buffers.blocked, found, found_count, steps);
  }
  if (voxel_steps != nullptr) *voxel_steps += steps;
  return {found.data(), found_count};
}

}  // namespace ipp::planning
