#pragma once

#include <array>
#include <bitset>
#include <cstdint>
#include <functional>
#include <memory>
#include <unordered_map>
#include <utility>
#include <vector>

#include "change_history.h"
#include "reusable_queue.h"
#include "tsdf_layer.h"

namespace ipp::map {

struct DistanceFieldConfig {
  // Distances are kept up to here and reported as this beyond; keep it above
  // the collision radius. At most DistanceField::kMaxVoxels voxels.
  double max_distance_m = 2.0;
  // Unknown voxels count as obstacles (the planner's setting: unknown space is
  // not traversable), or only occupied ones do.
  bool unknown_is_obstacle = true;
  // Edge of the field's voxels, rounded down to a whole multiple of the
  // TSDF's voxel size (at least one TSDF voxel). A field voxel is an obstacle
  // when any TSDF voxel inside it is: checking a metre-wide collision radius
  // needs no finer grid, and a finer TSDF keeps its detail without
  // multiplying the wavefronts' work.
  double voxel_size_m = 0.10;
};

// Euclidean distance from each voxel to the nearest obstacle voxel (centre to
// centre), kept up to date incrementally from the TSDF's state changes with
// raise and lower wavefronts (Lau et al., as in voxblox and FIESTA). Never
// nearer than the nearest obstacle; at a few voxels farther by a fraction of
// a voxel, where a wavefront passed on an obstacle that is not quite the
// nearest (the tests bound it: distance_field_test.cpp). Each
// voxel stores the offset to its nearest obstacle (3 bytes), so a query is
// one lookup. The field has its own grid (grid()), whose voxels each cover
// a cube of TSDF voxels; VoxelIndex arguments are indices of that grid.
class DistanceField {
 public:
  // The farthest distance kept, in the field's voxels: distances are kept
  // in a signed byte.
  static constexpr int kMaxVoxels = 127;

  DistanceField(const TsdfLayer& tsdf, const DistanceFieldConfig& config);

  const DistanceFieldConfig& config() const { return config_; }
  const VoxelGrid& grid() const { return grid_; }

  // Applies one integration's changes (blocks the TSDF allocated, voxels
  // whose state changed).
  void update(const std::vector<BlockIndex>& new_blocks,
              const std::vector<VoxelIndex>& state_changes);
  // Per update or clearing, the box holding every point whose distance it
  // may have changed: the voxels whose state changed, the blocks new to the
  // TSDF, or the clearing's bounds, widened by max_distance_m and the
  // field's voxels.
  const ChangeHistory& changes() const { return changes_; }

  // Unknown voxels inside the sphere count as free from now on (space the
  // vehicle has been in).
  void add_clearing_sphere(const Eigen::Vector3d& centre, double radius_m);
  // The same for an upright cylinder (the start: wide, but no deeper than
  // the vehicle is tall, so that an unseen floor stays an obstacle).
  void add_clearing_cylinder(const Eigen::Vector3d& centre, double radius_m, double half_height_m);

  // How many blocks a clearing of the box centre +- half_extent (the
  // sphere's or cylinder's bounds) would add to the field.
  std::size_t blocks_new_to_clearing(const Eigen::Vector3d& centre,
                                     const Eigen::Vector3d& half_extent) const;

  // Distance in metres, capped at max_distance_m; 0 inside obstacles.
  double distance(const Eigen::Vector3d& point) const;
  double distance(const VoxelIndex& voxel) const;

  bool is_obstacle(const VoxelIndex& voxel) const;
  // Inside a clearing sphere.
  bool is_cleared(const VoxelIndex& voxel) const;
  std::size_t block_count() const { return blocks_.size(); }
  std::size_t bytes() const;

 private:
  static constexpr int8_t kFar = INT8_MIN;

  // Offset from a voxel to its nearest obstacle, in voxels; x == kFar when
  // none is within max_distance_m.
  struct Offset {
    int8_t x = 0, y = 0, z = 0;
  };

  struct Block {
    std::array<Offset, kBlockVoxels> offsets;
    // Inside a clearing sphere: unknown counts as free.
    std::bitset<kBlockVoxels> cleared;
    // Waiting in the lower wave: a voxel whose offset improves again before
    // its turn is not queued twice (it spreads its latest offset once).
    std::bitset<kBlockVoxels> lowering;
    // The six face neighbours (+x, -x, +y, -y, +z, -z) where allocated: the
    // wavefronts step voxel by voxel without hashing.
    std::array<Block*, 6> neighbours{};
  };

  // A voxel's slot in an allocated block.
  struct Slot {
    Block* block = nullptr;
    int linear = 0;
    bool far() const { return block->offsets[linear].x == kFar; }
    VoxelIndex offset() const {
      const Offset& o = block->offsets[linear];
      return {o.x, o.y, o.z};
    }
    void set_offset(const VoxelIndex& o) const {
      block->offsets[linear] = {static_cast<int8_t>(o.x()), static_cast<int8_t>(o.y()),
                                static_cast<int8_t>(o.z())};
    }
    void set_far() const { block->offsets[linear].x = kFar; }
  };

  // A voxel waiting in a wavefront, with its slot.
  struct Queued {
    VoxelIndex voxel;
    Slot slot;
    // Its offset was written in this update, to an obstacle that is one:
    // the lower wave need not look that obstacle up again.
    bool offset_checked = true;
  };
  struct QueuedRaise {
    Queued queued;
    VoxelIndex removed;
  };

  Slot slot(const VoxelIndex& voxel) const;
  // Lookups of voxels that come in block order: the last block (of this
  // field and of the TSDF) is remembered instead of hashed again.
  Slot nearby_slot(const VoxelIndex& voxel);
  // The slot of voxel + kNeighbours[direction] (no block when unallocated).
  [[gnu::always_inline]] static Slot step(const Slot& from, const VoxelIndex& voxel, int direction);
  bool nearby_is_obstacle(const VoxelIndex& voxel);
  Block& allocate(const BlockIndex& index);
  // The first and last block of a clearing's box.
  std::pair<BlockIndex, BlockIndex> clearing_blocks(const Eigen::Vector3d& centre,
                                                    const Eigen::Vector3d& half_extent) const;
  // Clears the voxels of the box centre +- half_extent whose centres are
  // `inside`.
  void clear_inside(const Eigen::Vector3d& centre, const Eigen::Vector3d& half_extent,
                    const std::function<bool(const Eigen::Vector3d&)>& inside);
  // Re-examines one voxel whose obstacle status may have changed.
  void reconsider(const VoxelIndex& voxel);
  void propagate();
  void raise(const Queued& self, const VoxelIndex& removed);
  void lower(const Queued& self);
  [[gnu::always_inline]] void enqueue_lower(const Queued& queued);
  // Whether any TSDF voxel inside the field's `voxel` is an obstacle, with
  // `state_of` giving a TSDF voxel's state.
  template <typename StateOf>
  bool covers_obstacle(const VoxelIndex& voxel, bool cleared, StateOf&& state_of) const;
  VoxelState nearby_tsdf_state(const VoxelIndex& tsdf_voxel);
  // Allocates the field's blocks that cover a new TSDF block.
  void allocate_covering(const BlockIndex& tsdf_block);
  // The field voxel that holds a TSDF voxel.
  VoxelIndex covering(const VoxelIndex& tsdf_voxel) const;
  void record_change(const std::vector<BlockIndex>& new_blocks,
                     const std::vector<VoxelIndex>& state_changes);
  // `changed` widened by how far from a voxel its change moves distances.
  Eigen::AlignedBox3d with_reach(const Eigen::AlignedBox3d& changed) const;

  const TsdfLayer& tsdf_;
  DistanceFieldConfig config_;
  // TSDF voxels per field voxel along each axis.
  int coarsening_;
  VoxelGrid grid_;
  int max_voxels_;
  std::unordered_map<BlockIndex, std::unique_ptr<Block>, IndexHash> blocks_;
  // Voxels whose obstacle was removed, with that obstacle.
  ReusableQueue<QueuedRaise> raise_;
  ReusableQueue<Queued> lower_;
  BlockIndex cached_index_ = BlockIndex::Zero();
  Block* cached_block_ = nullptr;
  bool cache_valid_ = false;
  BlockIndex cached_tsdf_index_ = BlockIndex::Zero();
  const TsdfBlock* cached_tsdf_block_ = nullptr;
  bool tsdf_cache_valid_ = false;
  ChangeHistory changes_;
};

}  // namespace ipp::map
