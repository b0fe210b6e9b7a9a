#include "visibility.h"

#include "farthest_point_directions.h"

#include <algorithm>
#include <bit>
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

constexpr int kBlockLayer = map::kBlockSide * map::kBlockSide;

// Neighbouring rays stopped within this many voxels of each other are taken
// to have met one surface. With two voxels, the surface between rays that met
// a wall at a glancing angle went unseen: in the planner benchmark's
// corridors at f_sub 1, iterative casting found 97.96 % of the voxels dense
// casting reported; with one voxel, 99.00 %.
constexpr double kSurfaceStepVoxels = 1.0;

// The closest spacing of the ray sequence, as a share of f_sub voxels seen
// at the full range (see the constructor).
constexpr double kSpacingAtRange = 0.674;

// Distances along a ray in the walk, in fixed point of 2^-40 m: the axis of
// the nearest voxel boundary is then picked by integer compares and masks,
// with no branch (iterative rays start anywhere, which leaves a branch
// predictor no pattern of axes to learn) and a short chain of dependent
// instructions per step.
constexpr double kFixedPerMetre = 1099511627776.0;
// 2^21 m, farther than any ray goes (the server caps the range at
// limits.max_camera_range_m, 100 m by default): never the nearest boundary,
// and a far boundary plus a far step still fits.
constexpr int64_t kFixedFar = int64_t{1} << 61;
// Distances along a ray are not negative: where rounding puts the next
// boundary a hair behind the start, it is taken as at the start.
int64_t to_fixed(double metres) {
  constexpr double kFarMetres = static_cast<double>(kFixedFar) / kFixedPerMetre;
  const double ahead = std::max(metres, 0.0);
  return ahead < kFarMetres ? static_cast<int64_t>(ahead * kFixedPerMetre) : kFixedFar;
}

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

// The block a ray's voxel lies in; kept from ray to ray of a cast, whose
// rays mostly start in the block the one before started in.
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
  }
  void cross(int axis, int step) {
    block_index_[axis] += step;
    block_ = window_->block(block_index_);
  }
  map::VoxelSample sample(int linear) const {
    if (block_ == nullptr) return {};
    const map::VoxelState state = block_->state(linear);
    if (state != map::VoxelState::kOccupied) return {state, 0.0f, 0.0f};
    return {state, block_->distance(linear), block_->weight(linear)};
  }

 private:
  BlockWindow* window_;
  map::BlockIndex block_index_ = map::BlockIndex::Zero();
  const map::TsdfBlock* block_ = nullptr;
  bool valid_ = false;
};

// Marks voxels of a cube around the viewpoint already reported, so that each
// is reported once without sorting; the bits live in the caller's buffers.
// Rows and layers of the cube take a power of two of bits, so that a bit
// gives back its voxel by shifts.
class VisibilityCaster::Visited {
 public:
  Visited(const map::VoxelIndex& centre, int radius, std::vector<uint64_t>& bits)
      : origin_(centre - map::VoxelIndex::Constant(radius)),
        shift_(std::bit_width(static_cast<unsigned>(2 * radius + 1))),
        bits_(bits) {
    const std::size_t count = (std::size_t{1} << (2 * shift_)) * (2 * radius + 1);
    bits_.assign((count + 63) / 64, 0);
  }

  std::size_t bit_of(const map::VoxelIndex& voxel) const {
    const map::VoxelIndex local = voxel - origin_;
    return (static_cast<std::size_t>(local.z()) << (2 * shift_)) |
           (static_cast<std::size_t>(local.y()) << shift_) | static_cast<std::size_t>(local.x());
  }
  map::VoxelIndex voxel_of(std::size_t bit) const {
    const std::size_t row = (std::size_t{1} << shift_) - 1;
    return origin_ + map::VoxelIndex(static_cast<int>(bit & row),
                                     static_cast<int>((bit >> shift_) & row),
                                     static_cast<int>(bit >> (2 * shift_)));
  }
  // How far a bit moves with a step along an axis.
  std::ptrdiff_t stride(int axis) const { return std::ptrdiff_t{1} << (axis * shift_); }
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
  int shift_;
  std::vector<uint64_t>& bits_;
};

// How many more steps a ray may take along each axis before anything but
// its voxel changes there (it enters another block, or enters or leaves the
// target): three counts in one word, each below a guard bit. A step takes
// one from its axis's count, and a cleared guard bit shows that the count
// had run out, so that one test a step watches all three axes.
class VisibilityCaster::StepAllowance {
  static constexpr int kFieldBits = 16;

 public:
  // For an axis the ray does not move along.
  static constexpr int kUnlimited = (1 << (kFieldBits - 1)) - 1;

  static uint64_t unit(int axis) { return uint64_t{1} << (kFieldBits * axis); }
  void set(int axis, int steps) {
    const int shift = kFieldBits * axis;
    word_ = (word_ & ~(kField << shift)) | ((kGuard | static_cast<uint64_t>(steps)) << shift);
  }
  void take(uint64_t unit) { word_ -= unit; }
  bool ran_out() const { return (word_ & kGuards) != kGuards; }

 private:
  static constexpr uint64_t kField = (uint64_t{1} << kFieldBits) - 1;
  static constexpr uint64_t kGuard = uint64_t{1} << (kFieldBits - 1);
  static constexpr uint64_t kGuards = kGuard | kGuard << kFieldBits | kGuard << (2 * kFieldBits);
  uint64_t word_ = kGuards;
};

VisibilityCaster::VisibilityCaster(const map::TsdfLayer& tsdf, const ViewConfig& config)
    : tsdf_(tsdf),
      config_(config),
      target_first_(first_voxel_within(config.target_min, tsdf.grid().voxel_size())),
      target_last_(last_voxel_within(config.target_max, tsdf.grid().voxel_size())),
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
  // viewpoint in the planner benchmark's room, free ones counted, when they
  // were reported), the density the presets were tuned with. Never finer
  // than rays that start within the range, which iterative casting would not
  // cast. One voxel near the viewpoint, not f_sub voxels as in the paper:
  // with f_sub = 3 that thinned near space like far space and explored the
  // maze markedly slower.
  const double spacing_at_range = config.subsampling * voxel / config.range_m;
  const double finest_cast = voxel / (std::numbers::sqrt2 * config.range_m);
  const auto sequence = farthest_point_directions(
      config.vertical_fov_rad / 2.0, std::max(kSpacingAtRange * spacing_at_range, finest_cast));
  rays_.reserve(sequence.size());
  const double section_width = 2.0 * std::numbers::pi / config.yaw_sections;
  // The centre of a voxel the ray enters lies within half a voxel's
  // horizontal diagonal of the entry point, seen from the viewpoint at an
  // angle below asin(reach / horizontal distance) from the ray; the margin
  // covers rounding.
  const double lateral_reach = std::numbers::sqrt2 / 2.0 * voxel;
  constexpr double kAngleMargin = 1e-4;
  for (const SequencedDirection& sequenced : sequence) {
    Ray ray;
    ray.direction = sequenced.direction;
    for (int axis = 0; axis < 3; ++axis) {
      const double d = ray.direction[axis];
      ray.step[axis] = d > 0 ? 1 : (d < 0 ? -1 : 0);
      ray.t_delta[axis] = d != 0 ? to_fixed(voxel / std::abs(d)) : kFixedFar;
    }
    double azimuth = std::atan2(ray.direction.y(), ray.direction.x());
    if (azimuth < 0.0) azimuth += 2.0 * std::numbers::pi;
    ray.section = std::min(config.yaw_sections - 1, static_cast<int>(azimuth / section_width));
    // The angles to the nearer border of the section and the farther one,
    // less the margin.
    const double above_lower = azimuth - ray.section * section_width;
    const bool lower_nearer = above_lower < section_width / 2.0;
    const double near_border =
        (lower_nearer ? above_lower : section_width - above_lower) - kAngleMargin;
    const double far_border =
        (lower_nearer ? section_width - above_lower : above_lower) - kAngleMargin;
    const double border = (ray.section + (lower_nearer ? 0 : 1)) * section_width;
    // Pointing into the ray's section.
    ray.border_normal = lower_nearer ? Eigen::Vector2d(-std::sin(border), std::cos(border))
                                     : Eigen::Vector2d(std::sin(border), -std::cos(border));
    ray.section_across =
        (ray.section + (lower_nearer ? config.yaw_sections - 1 : 1)) % config.yaw_sections;
    // From where the entry point is farther out horizontally than the reach
    // the centres stay short of a border that far from the ray (up to a
    // quarter turn).
    const auto clear_of = [&](double angle_to_border) {
      const double horizontal = ray.direction.head<2>().norm() *
                                std::sin(std::min(angle_to_border, std::numbers::pi / 2.0));
      return angle_to_border > 0.0 && horizontal > 0.0 ? lateral_reach / horizontal
                                                       : std::numeric_limits<double>::infinity();
    };
    ray.whole_section_from = to_fixed(clear_of(near_border));
    ray.one_border_from = to_fixed(clear_of(far_border));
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

int VisibilityCaster::section_of(const map::VoxelIndex& voxel,
                                 const Eigen::Vector3d& origin) const {
  const Eigen::Vector3d offset = tsdf_.grid().centre_of(voxel) - origin;
  return std::min(config_.yaw_sections - 1,
                  static_cast<int>(pseudo_azimuth(offset.x(), offset.y()) * config_.yaw_sections));
}

int VisibilityCaster::section_beside(const Ray& ray, const map::VoxelIndex& voxel,
                                     const Eigen::Vector3d& origin) const {
  const Eigen::Vector2d offset = tsdf_.grid().centre_of(voxel).head<2>() - origin.head<2>();
  return ray.border_normal.dot(offset) < 0.0 ? ray.section_across : ray.section;
}

int VisibilityCaster::free_steps(int axis, int index, int step) const {
  if (step == 0) return StepAllowance::kUnlimited;
  const int first = target_first_[axis];
  const int last = target_last_[axis];
  const int in_block = index & (map::kBlockSide - 1);
  if (step > 0) {
    return std::min(map::kBlockSide - 1 - in_block,
                    index < first ? first - 1 - index : last - index);
  }
  return std::min(in_block, index > last ? index - last - 1 : index - first);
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
  // Amanatides-Woo traversal from the start point to the range. A step moves
  // the voxel's visited bit and its index in the block, and takes from the
  // allowance of its axis; the voxel's own index, its block and whether it
  // lies in the target are looked at only when an allowance runs out.
  const Ray& ray = rays_[ray_index];
  const double voxel = tsdf_.grid().voxel_size();
  const Eigen::Vector3d start = origin + ray.direction * start_m;
  const map::VoxelIndex first = tsdf_.grid().voxel_of(start);
  struct Axis {
    // As of the last time its allowance was set.
    int index;
    int step;
    int allowance;
    // The index at which the ray leaves the target.
    int leaves_at;
  };
  struct Move {
    std::ptrdiff_t bit;
    int linear;
    uint64_t unit;
  };
  std::array<Axis, 3> axes;
  std::array<Move, 3> moves;
  StepAllowance allowance;
  // Where the ray crosses the next boundary along each axis.
  std::array<int64_t, 3> t_next;
  int outside_axes = 0;
  for (int axis = 0; axis < 3; ++axis) {
    const int step = ray.step[axis];
    const double boundary = (first[axis] + (step > 0 ? 1 : 0)) * voxel;
    t_next[axis] =
        step != 0 ? to_fixed(start_m + (boundary - start[axis]) / ray.direction[axis]) : kFixedFar;
    const bool below = first[axis] < target_first_[axis];
    const bool above = first[axis] > target_last_[axis];
    // Outside the box and moving away from it: the ray cannot come back.
    if ((below && step <= 0) || (above && step >= 0)) return start_m;
    outside_axes += below || above;
    const int free = free_steps(axis, first[axis], step);
    axes[axis] = {first[axis], step, free,
                  step > 0 ? target_last_[axis] + 1 : target_first_[axis] - 1};
    allowance.set(axis, free);
    moves[axis] = {step * visited.stride(axis),
                   step * (axis == 0 ? 1 : (axis == 1 ? map::kBlockSide : kBlockLayer)),
                   StepAllowance::unit(axis)};
  }
  // The cursor and the count in locals, which the slots written cannot
  // alias, so that they stay in registers.
  BlockCursor here = cursor;
  here.enter(first);
  int linear = map::VoxelGrid::linear_in_block(first);
  std::size_t bit = visited.bit_of(first);
  // Room for a voxel per step.
  if (found.size() < found_count + max_ray_steps_) found.resize(2 * (found_count + max_ray_steps_));
  VisibleVoxel* const slots = found.data();
  std::size_t count = found_count;
  if (start_m > config_.range_m) return config_.range_m;
  // Where the ray entered the voxel it is in.
  int64_t t = to_fixed(start_m);
  const int64_t range = to_fixed(config_.range_m);
  auto [tx, ty, tz] = t_next;
  bool reached_range = false;
  int steps = 0;
  while (true) {
    ++steps;
    const bool inside = outside_axes == 0;
    const map::VoxelSample sample = here.sample(linear);
    // Field by field: copying the sample whole would load back, wider, the
    // fields just stored.
    const auto record = [&](VisibleVoxel& slot) {
      slot.index = visited.voxel_of(bit);
      slot.sample.state = sample.state;
      slot.sample.distance_m = sample.distance_m;
      slot.sample.weight = sample.weight;
      slot.section = t >= ray.whole_section_from ? ray.section
                     : t >= ray.one_border_from  ? section_beside(ray, slot.index, origin)
                                                 : section_of(slot.index, origin);
    };
    // Free voxels are passed through unreported: no gain counts them.
    if (sample.state != map::VoxelState::kFree) {
      if constexpr (kMode == CastMode::kDense) {
        // Most voxels of dense rays were found by the rays before: a branch
        // that is mostly not taken.
        if (inside && visited.first_visit(bit)) record(slots[count++]);
      } else {
        // Iterative rays find new voxels too often and too irregularly for
        // a branch predictor: the slot is written in any case and kept if
        // new (a branch was no faster in three paired runs, free voxels left
        // out as now).
        record(slots[count]);
        count += static_cast<std::size_t>(visited.first_visit(bit) & inside);
      }
    }
    if (sample.state == map::VoxelState::kOccupied) break;
    // The axis of the nearest boundary as masks, all ones for it.
    const int64_t y_before_x = -static_cast<int64_t>(ty < tx);
    const int64_t t_xy = std::min(ty, tx);
    const int64_t z_first = -static_cast<int64_t>(tz < t_xy);
    const int64_t y_first = y_before_x & ~z_first;
    const int64_t x_first = ~(z_first | y_first);
    t = std::min(tz, t_xy);
    if (t > range) {
      reached_range = true;
      break;
    }
    tx += ray.t_delta[0] & x_first;
    ty += ray.t_delta[1] & y_first;
    tz += ray.t_delta[2] & z_first;
    const int axis = static_cast<int>((y_first & 1) | (z_first & 2));
    const Move& move = moves[axis];
    bit += static_cast<std::size_t>(move.bit);
    allowance.take(move.unit);
    if (!allowance.ran_out()) [[likely]] {
      linear += move.linear;
      continue;
    }
    Axis& along = axes[axis];
    along.index += along.step * (along.allowance + 1);
    if (along.index == along.leaves_at) break;
    const bool enters_block =
        (along.index & (map::kBlockSide - 1)) == (along.step > 0 ? 0 : map::kBlockSide - 1);
    if (enters_block) {
      here.cross(axis, along.step);
      linear -= (map::kBlockSide - 1) * move.linear;
    } else {
      linear += move.linear;
    }
    // Reaching the target's near side along an axis is entering it there.
    outside_axes -= along.index == (along.step > 0 ? target_first_[axis] : target_last_[axis]);
    along.allowance = free_steps(axis, along.index, along.step);
    allowance.set(axis, along.allowance);
  }
  cursor = here;
  found_count = count;
  voxel_steps += steps;
  return reached_range ? config_.range_m : static_cast<double>(t) / kFixedPerMetre;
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
