#include "distance_field.h"

#include <functional>

#include <algorithm>
#include <cmath>
#include <limits>

namespace ipp::map {
namespace {

const std::array<VoxelIndex, 6> kNeighbours = {VoxelIndex(1, 0, 0), VoxelIndex(-1, 0, 0),
                                               VoxelIndex(0, 1, 0), VoxelIndex(0, -1, 0),
                                               VoxelIndex(0, 0, 1), VoxelIndex(0, 0, -1)};
// Distance between neighbours along each axis in a block's linear index.
constexpr std::array<int, 3> kStrides = {1, kBlockSide, kBlockVoxels / kBlockSide};

}  // namespace

DistanceField::DistanceField(const TsdfLayer& tsdf, const DistanceFieldConfig& config)
    : tsdf_(tsdf),
      config_(config),
      coarsening_(std::max(
          1, static_cast<int>(std::floor(config.voxel_size_m / tsdf.grid().voxel_size() + 1e-6)))),
      grid_(tsdf.grid().voxel_size() * coarsening_),
      max_voxels_(std::clamp(
          static_cast<int>(std::ceil(config.max_distance_m / grid_.voxel_size())), 1, kMaxVoxels)) {
}

VoxelIndex DistanceField::covering(const VoxelIndex& tsdf_voxel) const {
  if (coarsening_ == 1) return tsdf_voxel;
  return tsdf_voxel.unaryExpr(
      [this](int i) { return i >= 0 ? i / coarsening_ : -((-i + coarsening_ - 1) / coarsening_); });
}

DistanceField::Slot DistanceField::slot(const VoxelIndex& voxel) const {
  const auto it = blocks_.find(VoxelGrid::block_of(voxel));
  if (it == blocks_.end()) return {};
  return {it->second.get(), VoxelGrid::linear_in_block(voxel)};
}

DistanceField::Slot DistanceField::nearby_slot(const VoxelIndex& voxel) {
  const BlockIndex index = VoxelGrid::block_of(voxel);
  if (!cache_valid_ || index != cached_index_) {
    const auto it = blocks_.find(index);
    cached_block_ = it == blocks_.end() ? nullptr : it->second.get();
    cached_index_ = index;
    cache_valid_ = true;
  }
  if (cached_block_ == nullptr) return {};
  return {cached_block_, VoxelGrid::linear_in_block(voxel)};
}

inline DistanceField::Slot DistanceField::step(const Slot& from, const VoxelIndex& voxel,
                                               int direction) {
  const int axis = direction / 2;
  const bool forward = direction % 2 == 0;
  const int local = voxel[axis] & (kBlockSide - 1);
  const int stride = kStrides[axis];
  if (forward && local == kBlockSide - 1) {
    return {from.block->neighbours[direction], from.linear - (kBlockSide - 1) * stride};
  }
  if (!forward && local == 0) {
    return {from.block->neighbours[direction], from.linear + (kBlockSide - 1) * stride};
  }
  return {from.block, from.linear + (forward ? stride : -stride)};
}

VoxelState DistanceField::nearby_tsdf_state(const VoxelIndex& tsdf_voxel) {
  const BlockIndex index = VoxelGrid::block_of(tsdf_voxel);
  if (!tsdf_cache_valid_ || index != cached_tsdf_index_) {
    cached_tsdf_block_ = tsdf_.block(index);
    cached_tsdf_index_ = index;
    tsdf_cache_valid_ = true;
  }
  if (cached_tsdf_block_ == nullptr) return VoxelState::kUnknown;
  return tsdf_.obstacle_state_in(*cached_tsdf_block_, VoxelGrid::linear_in_block(tsdf_voxel));
}

template <typename StateOf>
bool DistanceField::covers_obstacle(const VoxelIndex& voxel, bool cleared,
                                    StateOf&& state_of) const {
  const bool unknown_blocks = config_.unknown_is_obstacle && !cleared;
  const auto blocks_the_way = [&](VoxelState state) {
    return state == VoxelState::kOccupied || (state == VoxelState::kUnknown && unknown_blocks);
  };
  const VoxelIndex first = voxel * coarsening_;
  // One voxel (the default): its own state, without a block lookup more.
  if (coarsening_ == 1) return blocks_the_way(state_of(first));
  const VoxelIndex last = first + VoxelIndex::Constant(coarsening_ - 1);
  // TSDF block by block (a field voxel spans up to two along each axis): a
  // block the TSDF has not allocated is unknown throughout, decided at once,
  // so that clearing a wide sphere of unmapped space does not read its
  // voxels one by one (coarsening^3 each).
  const BlockIndex first_block = VoxelGrid::block_of(first);
  const BlockIndex last_block = VoxelGrid::block_of(last);
  for (int bz = first_block.z(); bz <= last_block.z(); ++bz) {
    for (int by = first_block.y(); by <= last_block.y(); ++by) {
      for (int bx = first_block.x(); bx <= last_block.x(); ++bx) {
        const BlockIndex block(bx, by, bz);
        if (tsdf_.block(block) == nullptr) {
          if (unknown_blocks) return true;
          continue;
        }
        const VoxelIndex low = first.cwiseMax(VoxelGrid::first_voxel_of(block));
        const VoxelIndex high =
            last.cwiseMin(VoxelGrid::first_voxel_of(block) + VoxelIndex::Constant(kBlockSide - 1));
        for (int z = low.z(); z <= high.z(); ++z) {
          for (int y = low.y(); y <= high.y(); ++y) {
            for (int x = low.x(); x <= high.x(); ++x) {
              if (blocks_the_way(state_of(VoxelIndex(x, y, z)))) return true;
            }
          }
        }
      }
    }
  }
  return false;
}

bool DistanceField::nearby_is_obstacle(const VoxelIndex& voxel) {
  const Slot s = nearby_slot(voxel);
  const bool cleared = s.block != nullptr && s.block->cleared[s.linear];
  return covers_obstacle(voxel, cleared,
                         [this](const VoxelIndex& v) { return nearby_tsdf_state(v); });
}

DistanceField::Block& DistanceField::allocate(const BlockIndex& index) {
  auto& block = blocks_[index];
  if (block) return *block;
  cache_valid_ = false;
  block = std::make_unique<Block>();
  // A voxel of an unallocated block was unknown: an obstacle when unknown
  // space is, with nothing near it otherwise (the lower wave allocates
  // blocks it reaches).
  block->offsets.fill({config_.unknown_is_obstacle ? int8_t{0} : kFar, 0, 0});
  for (int direction = 0; direction < 6; ++direction) {
    const auto it = blocks_.find(index + kNeighbours[direction]);
    if (it == blocks_.end()) continue;
    block->neighbours[direction] = it->second.get();
    it->second->neighbours[direction ^ 1] = block.get();  // the opposite direction
  }
  return *block;
}

bool DistanceField::is_cleared(const VoxelIndex& voxel) const {
  const Slot s = slot(voxel);
  return s.block != nullptr && s.block->cleared[s.linear];
}

bool DistanceField::is_obstacle(const VoxelIndex& voxel) const {
  return covers_obstacle(voxel, is_cleared(voxel),
                         [this](const VoxelIndex& v) { return tsdf_.obstacle_state(v); });
}

void DistanceField::reconsider(const VoxelIndex& voxel) {
  const Slot s = nearby_slot(voxel);
  const bool was = !s.far() && s.offset().isZero();
  const bool now = nearby_is_obstacle(voxel);
  if (now && !was) {
    s.set_offset(VoxelIndex::Zero());
    enqueue_lower({voxel, s});
  } else if (!now && was) {
    s.set_far();
    raise_.push({{voxel, s}, voxel});
  }
}

void DistanceField::update(const std::vector<BlockIndex>& new_blocks,
                           const std::vector<VoxelIndex>& state_changes) {
  tsdf_cache_valid_ = false;  // the TSDF may have new blocks since
  for (const auto& index : new_blocks) allocate_covering(index);
  VoxelIndex last = VoxelIndex::Constant(std::numeric_limits<int>::min());
  for (const auto& tsdf_voxel : state_changes) {
    const VoxelIndex voxel = covering(tsdf_voxel);
    if (voxel == last) continue;  // neighbours along x share a field voxel
    last = voxel;
    reconsider(voxel);
  }
  propagate();
  record_change(new_blocks, state_changes);
}

void DistanceField::record_change(const std::vector<BlockIndex>& new_blocks,
                                  const std::vector<VoxelIndex>& state_changes) {
  // A new block's unknown voxels may be obstacles the wavefronts had not
  // seen.
  Eigen::AlignedBox3d changed;
  const double tsdf_voxel = tsdf_.grid().voxel_size();
  for (const auto& block : new_blocks) {
    const VoxelIndex first = VoxelGrid::first_voxel_of(block);
    changed.extend(first.cast<double>() * tsdf_voxel);
    changed.extend((first + VoxelIndex::Constant(kBlockSide)).cast<double>() * tsdf_voxel);
  }
  for (const auto& voxel : state_changes) {
    changed.extend(voxel.cast<double>() * tsdf_voxel);
    changed.extend((voxel + VoxelIndex::Ones()).cast<double>() * tsdf_voxel);
  }
  changes_.record(with_reach(changed));
}

Eigen::AlignedBox3d DistanceField::with_reach(const Eigen::AlignedBox3d& changed) const {
  if (changed.isEmpty()) return changed;
  // A point reads its field voxel's distance, to obstacles field voxels
  // wide.
  const Eigen::Vector3d reach =
      Eigen::Vector3d::Constant(config_.max_distance_m + 2.0 * grid_.voxel_size());
  return {changed.min() - reach, changed.max() + reach};
}

void DistanceField::allocate_covering(const BlockIndex& tsdf_block) {
  const VoxelIndex first = VoxelGrid::first_voxel_of(tsdf_block);
  const BlockIndex low = VoxelGrid::block_of(covering(first));
  const BlockIndex high =
      VoxelGrid::block_of(covering(first + VoxelIndex::Constant(kBlockSide - 1)));
  for (int z = low.z(); z <= high.z(); ++z) {
    for (int y = low.y(); y <= high.y(); ++y) {
      for (int x = low.x(); x <= high.x(); ++x) allocate({x, y, z});
    }
  }
}

void DistanceField::add_clearing_sphere(const Eigen::Vector3d& centre, double radius_m) {
  clear_inside(centre, Eigen::Vector3d::Constant(radius_m), [&](const Eigen::Vector3d& p) {
    return (p - centre).squaredNorm() <= radius_m * radius_m;
  });
}

void DistanceField::add_clearing_cylinder(const Eigen::Vector3d& centre, double radius_m,
                                          double half_height_m) {
  clear_inside(centre, {radius_m, radius_m, half_height_m}, [&](const Eigen::Vector3d& p) {
    return (p - centre).head<2>().squaredNorm() <= radius_m * radius_m &&
           std::abs(p.z() - centre.z()) <= half_height_m;
  });
}

std::pair<BlockIndex, BlockIndex> DistanceField::clearing_blocks(
    const Eigen::Vector3d& centre, const Eigen::Vector3d& half_extent) const {
  return {VoxelGrid::block_of(grid_.voxel_of(centre - half_extent)),
          VoxelGrid::block_of(grid_.voxel_of(centre + half_extent))};
}

std::size_t DistanceField::blocks_new_to_clearing(const Eigen::Vector3d& centre,
                                                  const Eigen::Vector3d& half_extent) const {
  const auto [first_block, last_block] = clearing_blocks(centre, half_extent);
  std::size_t count = 0;
  for (int z = first_block.z(); z <= last_block.z(); ++z) {
    for (int y = first_block.y(); y <= last_block.y(); ++y) {
      for (int x = first_block.x(); x <= last_block.x(); ++x) {
        count += !blocks_.contains(BlockIndex(x, y, z));
      }
    }
  }
  return count;
}

void DistanceField::clear_inside(const Eigen::Vector3d& centre, const Eigen::Vector3d& half_extent,
                                 const std::function<bool(const Eigen::Vector3d&)>& inside) {
  tsdf_cache_valid_ = false;
  const VoxelIndex low = grid_.voxel_of(centre - half_extent);
  const VoxelIndex high = grid_.voxel_of(centre + half_extent);
  const auto [first_block, last_block] = clearing_blocks(centre, half_extent);
  for (int z = first_block.z(); z <= last_block.z(); ++z) {
    for (int y = first_block.y(); y <= last_block.y(); ++y) {
      for (int x = first_block.x(); x <= last_block.x(); ++x) allocate({x, y, z});
    }
  }
  for (int z = low.z(); z <= high.z(); ++z) {
    for (int y = low.y(); y <= high.y(); ++y) {
      for (int x = low.x(); x <= high.x(); ++x) {
        const VoxelIndex voxel(x, y, z);
        if (!inside(grid_.centre_of(voxel))) continue;
        const Slot s = nearby_slot(voxel);
        if (s.block->cleared[s.linear]) continue;
        s.block->cleared[s.linear] = true;
        reconsider(voxel);
      }
    }
  }
  propagate();
  // Freer space can fail a segment too: one leaving a root inside the
  // collision radius may not lose clearance it has gained (ClearanceRule).
  changes_.record(with_reach({centre - half_extent, centre + half_extent}));
}

void DistanceField::propagate() {
  // Raises first, so that the lower wave never spreads an obstacle that is
  // gone.
  while (!raise_.empty() || !lower_.empty()) {
    if (!raise_.empty()) {
      const QueuedRaise next = raise_.pop();
      raise(next.queued, next.removed);
    } else {
      const Queued next = lower_.pop();
      next.slot.block->lowering[next.slot.linear] = false;
      lower(next);
    }
  }
}

void DistanceField::raise(const Queued& self, const VoxelIndex& removed) {
  // The voxel forgot `removed`; neighbours that learnt it from here forget it
  // too, and those that know another obstacle start the lower wave again.
  for (int direction = 0; direction < 6; ++direction) {
    const VoxelIndex neighbour = self.voxel + kNeighbours[direction];
    const Slot s = step(self.slot, self.voxel, direction);
    if (s.block == nullptr) {
      // Unallocated space is unknown: an obstacle right next door.
      if (config_.unknown_is_obstacle && self.slot.far()) {
        self.slot.set_offset(kNeighbours[direction]);
        enqueue_lower({self.voxel, self.slot});
      }
      continue;
    }
    if (s.far()) continue;
    if (neighbour + s.offset() == removed && neighbour != removed) {
      s.set_far();
      raise_.push({{neighbour, s}, removed});
    } else {
      enqueue_lower({neighbour, s, false});
    }
  }
}

inline void DistanceField::enqueue_lower(const Queued& queued) {
  auto&& waiting = queued.slot.block->lowering[queued.slot.linear];
  if (waiting) return;
  waiting = true;
  lower_.push(queued);
}

void DistanceField::lower(const Queued& self) {
  if (self.slot.far()) return;
  const VoxelIndex obstacle = self.voxel + self.slot.offset();
  if (!self.offset_checked && !self.slot.offset().isZero() && !nearby_is_obstacle(obstacle)) {
    // A stale obstacle whose raise wave did not pass here.
    self.slot.set_far();
    raise_.push({self, obstacle});
    return;
  }
  const int max_squared = max_voxels_ * max_voxels_;
  const VoxelIndex towards = self.slot.offset();
  for (int direction = 0; direction < 6; ++direction) {
    // A neighbour towards the obstacle is nearer to it than this voxel: the
    // wave passed it on the way here.
    const int axis = direction / 2;
    if (towards[axis] * kNeighbours[direction][axis] > 0) continue;
    const VoxelIndex neighbour = self.voxel + kNeighbours[direction];
    const VoxelIndex offset = obstacle - neighbour;
    const int squared = offset.squaredNorm();
    if (squared > max_squared) continue;
    Slot s = step(self.slot, self.voxel, direction);
    if (s.block == nullptr) {
      if (config_.unknown_is_obstacle) continue;  // unknown: an obstacle itself
      allocate(VoxelGrid::block_of(neighbour));
      s = step(self.slot, self.voxel, direction);
    }
    if (!s.far() && s.offset().squaredNorm() <= squared) continue;
    s.set_offset(offset);
    enqueue_lower({neighbour, s});
  }
}

double DistanceField::distance(const VoxelIndex& voxel) const {
  const double max_distance = max_voxels_ * grid_.voxel_size();
  const Slot s = slot(voxel);
  if (s.block == nullptr) return config_.unknown_is_obstacle ? 0.0 : max_distance;
  if (s.far()) return max_distance;
  return std::min(max_distance, s.offset().cast<double>().norm() * grid_.voxel_size());
}

double DistanceField::distance(const Eigen::Vector3d& point) const {
  return distance(grid_.voxel_of(point));
}

std::size_t DistanceField::bytes() const {
  const std::size_t node_bytes = sizeof(BlockIndex) + sizeof(void*) * 2 + sizeof(std::size_t);
  return blocks_.size() * (sizeof(Block) + node_bytes) + blocks_.bucket_count() * sizeof(void*);
}

}  // namespace ipp::map
