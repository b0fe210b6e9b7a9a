#pragma once

namespace ipp::map {

// Parameters of the TSDF map of one session (DESIGN.md §4).
struct MapConfig {
  double voxel_size_m = 0.10;
  int truncation_voxels = 3;
  // Caps a voxel's accumulated weight so the map keeps adapting.
  double max_weight = 1e4;
  // A voxel whose weight is below this counts as unknown.
  double unknown_weight_epsilon = 1e-4;
  bool free_space_carving = true;
  // A voxel in which measured points fell in this many more frames than it
  // was seen free is an obstacle whatever its distance (VoxelClassifier):
  // structures thinner than a voxel (a wire, a post, an antenna) that rays
  // passing beside them carve stay in the collision map. 0 (the default)
  // turns it off: under the simulator's pose drift it also holds surfaces
  // where drift put them, which cost the maze series 3.5 points of explored
  // volume. The city mission sets 2, which keeps its roof antenna in the map
  // (README).
  int surface_evidence_frames = 0;
  bool octomap_enabled = true;
  // The collision distance field's voxel (DistanceFieldConfig::voxel_size_m).
  double distance_field_voxel_size_m = 0.10;

  double truncation_distance_m() const { return truncation_voxels * voxel_size_m; }
};

}  // namespace ipp::map
