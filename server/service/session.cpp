#include "session.h"

#include <chrono>

#include "config_conversion.h"
#include "frame_conversion.h"
#include "map/ply_writer.h"
#include "request_error.h"
#include "request_validation.h"

namespace ipp::service {
namespace {

// The distance field reaches a little beyond the collision radius so that
// the planner can keep a margin.
constexpr double kDistanceFieldMarginM = 0.5;

map::DistanceFieldConfig distance_config(const ipp::v1::SessionConfig& config) {
  return {.max_distance_m = config.planner().collision_radius_m() + kDistanceFieldMarginM,
          .unknown_is_obstacle = true};
}

// Releases a pending-frame slot on every path out of integrate().
class PendingSlot {
 public:
  PendingSlot(std::atomic<uint32_t>& pending, uint32_t limit) : pending_(pending) {
    if (pending_.fetch_add(1) >= limit) {
      pending_.fetch_sub(1);
      throw RequestError(
          grpc::StatusCode::RESOURCE_EXHAUSTED,
          "session has " + std::to_string(limit) + " frames waiting to be integrated; slow down");
    }
  }
  ~PendingSlot() { pending_.fetch_sub(1); }
  PendingSlot(const PendingSlot&) = delete;
  PendingSlot& operator=(const PendingSlot&) = delete;

 private:
  std::atomic<uint32_t>& pending_;
};

ipp::v1::VoxelState to_proto(map::VoxelState state) {
  switch (state) {
    case map::VoxelState::kFree:
      return ipp::v1::VOXEL_STATE_FREE;
    case map::VoxelState::kOccupied:
      return ipp::v1::VOXEL_STATE_OCCUPIED;
    case map::VoxelState::kUnknown:
      return ipp::v1::VOXEL_STATE_UNKNOWN;
  }
  return ipp::v1::VOXEL_STATE_UNSPECIFIED;
}

}  // namespace

Session::Session(ipp::v1::Session description, const ServerLimits& limits)
    : id_(description.session_id()),
      vehicle_id_(description.vehicle_id()),
      description_(std::move(description)),
      limits_(limits),
      map_(from_proto(description_.config().map()), distance_config(description_.config())) {}

ipp::v1::Session Session::describe() const {
  ipp::v1::Session out = description_;
  out.set_frames_integrated(frames_integrated_);
  return out;
}

ipp::v1::FrameAck Session::integrate(const ipp::v1::SensorFrame& frame) {
  ++frames_received_;
  try {
    validate_sensor_frame(frame, description_.camera(), limits_);
  } catch (const RequestError&) {
    ++frames_rejected_;
    throw;
  }
  PendingSlot slot(pending_frames_, limits_.max_pending_frames);
  const auto depth_frame = to_depth_frame(frame, description_.camera());
  ipp::v1::FrameAck ack;
  ack.set_sequence_number(frame.sequence_number());
  std::lock_guard lock(map_mutex_);
  if (sequences_.contains(frame.sequence_number())) {
    ++frames_duplicate_;
    ack.set_outcome(ipp::v1::FRAME_OUTCOME_DUPLICATE);
    ack.set_message("sequence number already integrated");
    return ack;
  }
  const auto start = std::chrono::steady_clock::now();
  if (!cleared_start_) {
    // Unknown space around the first pose counts as free, so that the
    // vehicle can leave the spot it starts in.
    const auto& p = frame.body_pose().position_m();
    map_.distance_field().add_clearing_sphere({p.x(), p.y(), p.z()},
                                              description_.config().planner().clearing_radius_m());
    cleared_start_ = true;
  }
  map_.integrate(depth_frame);
  sequences_.insert(frame.sequence_number());
  ++frames_integrated_;
  ack.set_outcome(ipp::v1::FRAME_OUTCOME_INTEGRATED);
  ack.set_integration_time_s(
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
  return ack;
}

ipp::v1::QueryMapResponse Session::query(const ipp::v1::QueryMapRequest& request) {
  if (static_cast<uint64_t>(request.points_m_size()) > limits_.max_query_points) {
    throw RequestError(grpc::StatusCode::RESOURCE_EXHAUSTED,
                       "points_m: " + std::to_string(request.points_m_size()) +
                           " points exceed the server limit of " +
                           std::to_string(limits_.max_query_points));
  }
  validate_finite_numbers(request, "");
  ipp::v1::QueryMapResponse response;
  response.mutable_samples()->Reserve(request.points_m_size());
  std::lock_guard lock(map_mutex_);
  const auto& tsdf = map_.tsdf();
  for (const auto& p : request.points_m()) {
    const Eigen::Vector3d point(p.x(), p.y(), p.z());
    const auto voxel = tsdf.at(point);
    auto* sample = response.add_samples();
    sample->set_state(to_proto(voxel.state));
    sample->set_weight(voxel.weight);
    const auto distance = tsdf.interpolated_distance(point);
    sample->set_interpolated(distance.has_value());
    sample->set_distance_m(distance.value_or(voxel.distance_m));
  }
  return response;
}

std::string Session::mesh_ply() {
  std::lock_guard lock(map_mutex_);
  return map::to_binary_ply(map_.mesh());
}

std::string Session::occupancy_map(ipp::v1::OccupancyFormat format) {
  std::lock_guard lock(map_mutex_);
  if (map_.occupancy() == nullptr) {
    throw RequestError(grpc::StatusCode::FAILED_PRECONDITION,
                       "the session's map has config.map.octomap_enabled = false");
  }
  return map_.occupancy()->serialise(format == ipp::v1::OCCUPANCY_FORMAT_OCTOMAP_OT
                                         ? map::OctomapFormat::kFull
                                         : map::OctomapFormat::kBinary);
}

ipp::v1::SessionStats Session::stats() {
  ipp::v1::SessionStats out;
  out.set_frames_received(frames_received_);
  out.set_frames_integrated(frames_integrated_);
  out.set_frames_duplicate(frames_duplicate_);
  out.set_frames_rejected(frames_rejected_);
  std::lock_guard lock(map_mutex_);
  const auto map_stats = map_.statistics();
  out.set_map_blocks(map_stats.blocks);
  out.set_map_voxels(map_stats.voxels);
  out.set_map_bytes(map_stats.tsdf_bytes + map_stats.distance_field_bytes);
  (*out.mutable_counters())["distance_field_blocks"] = map_.distance_field().block_count();
  (*out.mutable_counters())["sequence_intervals"] = sequences_.interval_count();
  for (const auto& [name, stage] : map_.timings().stages()) {
    auto* timing = out.add_timings();
    timing->set_stage(name);
    timing->set_count(stage.count);
    timing->set_total_s(stage.total_s);
    timing->set_mean_ms(stage.count ? 1e3 * stage.total_s / stage.count : 0.0);
    timing->set_max_ms(1e3 * stage.max_s);
  }
  return out;
}

}  // namespace ipp::service
