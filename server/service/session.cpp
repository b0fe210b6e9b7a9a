#include "session.h"

#include <fmt/format.h>

#include <spdlog/spdlog.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numbers>
#include <optional>

#include "config_conversion.h"
#include "conversion/vector_conversion.h"
#include "frame_conversion.h"
#include "map/obstacle_snapshot.h"
#include "map/ply_writer.h"
#include "planning_space.h"
#include "request_error.h"
#include "request_validation.h"
#include "session_scales.h"

namespace ipp::service {
namespace {

// How often a call waiting for the map or a mesh export looks whether it was
// given up.
constexpr auto kLockWaitPoll = std::chrono::milliseconds(50);

// One of at most `limit` calls counted by `count`, given back on every path
// out of the call; beyond, RESOURCE_EXHAUSTED with `refusal`.
class CountedSlot {
 public:
  CountedSlot(std::atomic<uint32_t>& count, uint32_t limit, const char* refusal) : count_(count) {
    if (count_.fetch_add(1) >= limit) {
      count_.fetch_sub(1);
      throw RequestError(grpc::StatusCode::RESOURCE_EXHAUSTED,
                         fmt::format(fmt::runtime(refusal), limit));
    }
  }
  ~CountedSlot() { count_.fetch_sub(1); }
  CountedSlot(const CountedSlot&) = delete;
  CountedSlot& operator=(const CountedSlot&) = delete;

 private:
  std::atomic<uint32_t>& count_;
};

// Yaw of a body orientation (rotation about world z).
double yaw_of(const ipp::v1::Quaternion& q) {
  return std::atan2(2.0 * (q.w() * q.z() + q.x() * q.y()),
                    1.0 - 2.0 * (q.y() * q.y() + q.z() * q.z()));
}

using conversion::to_proto;

ipp::v1::SegmentReason to_proto(planning::SegmentReason reason) {
  switch (reason) {
    case planning::SegmentReason::kNormal:
      return ipp::v1::SEGMENT_REASON_NORMAL;
    case planning::SegmentReason::kBacktracking:
      return ipp::v1::SEGMENT_REASON_BACKTRACKING;
    case planning::SegmentReason::kFinished:
      return ipp::v1::SEGMENT_REASON_FINISHED;
  }
  return ipp::v1::SEGMENT_REASON_UNSPECIFIED;
}

void add_stage_timings(const map::StageTimings& timings, ipp::v1::SessionStats& out) {
  for (const auto& [name, stage] : timings.stages()) {
    auto* timing = out.add_timings();
    timing->set_stage(name);
    timing->set_count(stage.count);
    timing->set_total_s(stage.total_s);
    timing->set_mean_ms(stage.count ? 1e3 * stage.total_s / stage.count : 0.0);
    timing->set_max_ms(1e3 * stage.max_s);
  }
}

// Expansions the real-time worker adds per turn at the map lock.
constexpr int kRealTimeBatch = 4;
// However long its units take: frames and requests wait for the batch.
constexpr std::chrono::milliseconds kRealTimeBatchTime{50};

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
      map_(from_proto(description_.config().map()), distance_config(description_.config())),
      sequences_(limits.max_sequence_intervals) {
  if (description_.mode() == ipp::v1::PLANNING_MODE_REAL_TIME) {
    worker_ = std::jthread([this](std::stop_token stop) { grow_tree_in_background(stop); });
  }
}

Session::~Session() {
  if (worker_.joinable()) {
    worker_.request_stop();
    worker_.join();
  }
}

void Session::grow_tree_in_background(std::stop_token stop) {
  while (!stop.stop_requested()) {
    bool grew = false;
    {
      std::lock_guard lock(map_mutex_);
      if (latest_pose_) {
        // An exception must not leave the thread (that ends the process):
        // the session keeps it for NextTrajectory to report.
        try {
          auto& planner = planner_locked();
          if (map_changed_) {
            planner.update();
            map_changed_ = false;
          }
          grew = planner.expand(kRealTimeBatch, kRealTimeBatchTime) > 0;
          tree_size_ = static_cast<uint32_t>(planner.tree().size());
        } catch (const std::exception& e) {
          worker_failure_ = e.what();
          spdlog::error("session {}: the planning worker stopped: {}", id_, e.what());
          return;
        }
      }
    }
    // Leave the lock to frames and requests; idle longer with nothing to do.
    std::this_thread::sleep_for(std::chrono::milliseconds(grew ? 1 : 20));
  }
}

planning::Planner& Session::planner_locked() {
  if (!planner_) {
    planner_ = std::make_unique<planning::Planner>(
        from_proto(description_.config().planner()), map_.tsdf(), map_.distance_field(),
        planning_space(description_), description_.seed());
    planner_->start(*latest_pose_);
  }
  return *planner_;
}

ipp::v1::Session Session::describe() const {
  ipp::v1::Session out = description_;
  out.set_frames_integrated(frames_integrated_);
  out.set_tree_size(tree_size_);
  out.set_max_budget_cpu_ms(limits_.max_budget_cpu_ms);
  out.set_max_budget_expansions(limits_.max_budget_expansions);
  out.set_max_query_points(limits_.max_query_points);
  out.set_budgets_under_way(static_cast<uint32_t>(budgets_under_way_.load()));
  out.set_calls_waiting(waiting_calls_.load());
  return out;
}

ipp::v1::FrameAck Session::integrate(const ipp::v1::SensorFrame& frame) {
  ++frames_received_;
  try {
    return validate_and_integrate(frame);
  } catch (const RequestError&) {
    ++frames_rejected_;
    throw;
  }
}

ipp::v1::FrameAck Session::validate_and_integrate(const ipp::v1::SensorFrame& frame) {
  validate_sensor_frame(frame, description_, limits_);
  const CountedSlot pending(
      pending_frames_, limits_.max_pending_frames,
      "session has {} frames waiting to be integrated (limits.max_pending_frames); slow down");
  const auto depth_frame = to_depth_frame(frame, description_.camera());
  ipp::v1::FrameAck ack;
  ack.set_sequence_number(frame.sequence_number());
  // What the frame alone makes invalid, whatever its number; what the map
  // has come to hold only counts for frames not integrated yet (a frame
  // sent again after a link loss is a duplicate, however full the map).
  check_view(depth_frame, frame.has_intrinsics() ? "intrinsics" : "camera.intrinsics");
  // Frames wait as long as it takes: max_pending_frames bounds how many.
  const std::lock_guard lock(map_mutex_);
  if (ended()) throw ended_error("the frame was not integrated");
  if (sequences_.contains(frame.sequence_number())) {
    ++frames_duplicate_;
    ack.set_outcome(ipp::v1::FRAME_OUTCOME_DUPLICATE);
    ack.set_message("sequence number already integrated");
    return ack;
  }
  const Eigen::Vector3d body(frame.body_pose().position_m().x(), frame.body_pose().position_m().y(),
                             frame.body_pose().position_m().z());
  check_map_growth(depth_frame, body);
  const auto start = std::chrono::steady_clock::now();
  // Unknown space where the vehicle's body has been counts as free, and at
  // the start around it at its own height: a forward camera never sees the
  // space right below and above itself, and the vehicle must leave the spot
  // it starts in.
  const Eigen::Vector3d clearing = clearing_half_extent();
  if (latest_pose_) {
    map_.distance_field().add_clearing_sphere(body, clearing.x());
  } else {
    map_.distance_field().add_clearing_cylinder(body, clearing.x(), clearing.z());
  }
  map_.integrate(depth_frame);
  sequences_.insert(frame.sequence_number());
  // The newest pose by sequence number: frames can arrive out of order.
  if (!latest_pose_ || frame.sequence_number() > latest_pose_sequence_) {
    const auto& p = frame.body_pose().position_m();
    latest_pose_ = planning::Pose4{{p.x(), p.y(), p.z()}, yaw_of(frame.body_pose().orientation())};
    latest_pose_sequence_ = frame.sequence_number();
  }
  map_changed_ = true;
  ++frames_integrated_;
  ack.set_outcome(ipp::v1::FRAME_OUTCOME_INTEGRATED);
  ack.set_integration_time_s(
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
  return ack;
}

Eigen::Vector3d Session::clearing_half_extent() const {
  const auto& planner = description_.config().planner();
  if (latest_pose_) return Eigen::Vector3d::Constant(planner.collision_radius_m());
  // Tall enough for the first nodes' clearance.
  return {planner.clearing_radius_m(), planner.clearing_radius_m(),
          planner.collision_radius_m() + planner.node_clearance_margin_m()};
}

void Session::check_view(const map::DepthFrame& frame, const std::string& intrinsics_path) const {
  const double box_blocks = map_.view_box_blocks(frame);
  if (!(box_blocks <= limits_.max_frame_blocks)) {
    throw RequestError(grpc::StatusCode::RESOURCE_EXHAUSTED,
                       intrinsics_path + ": the frame's view spans " + std::to_string(box_blocks) +
                           " map blocks, over the server limit of " +
                           std::to_string(limits_.max_frame_blocks) +
                           " (max_frame_blocks); a longer focal length or a shorter "
                           "camera.max_range_m narrows it");
  }
}

void Session::check_map_growth(const map::DepthFrame& frame, const Eigen::Vector3d& body) const {
  const std::size_t held = map_.tsdf().block_count();
  const std::size_t added = map_.blocks_new_to(frame);
  if (held + added > limits_.max_map_blocks) {
    throw RequestError(grpc::StatusCode::RESOURCE_EXHAUSTED,
                       "depth: the frame could add up to " + std::to_string(added) +
                           " blocks to a map of " + std::to_string(held) +
                           ", over the server limit of " + std::to_string(limits_.max_map_blocks) +
                           " (max_map_blocks)");
  }
  // Frames with nothing measured still clear space around the body: the
  // distance field has its own blocks to keep within the limit. Only those
  // the clearing adds: the field's blocks also follow the TSDF's, held to
  // the limit above, and a field past it that way would otherwise refuse
  // every frame, even one that adds nothing.
  const auto& field = map_.distance_field();
  const std::size_t cleared = field.blocks_new_to_clearing(body, clearing_half_extent());
  if (cleared > 0 && field.block_count() + cleared > limits_.max_map_blocks) {
    throw RequestError(grpc::StatusCode::RESOURCE_EXHAUSTED,
                       "body_pose.position_m: clearing the space around the vehicle could add " +
                           std::to_string(cleared) + " blocks to a distance field of " +
                           std::to_string(field.block_count()) + ", over the server limit of " +
                           std::to_string(limits_.max_map_blocks) + " (max_map_blocks)");
  }
}

ipp::v1::QueryMapResponse Session::query(const ipp::v1::QueryMapRequest& request,
                                         const map::StopRequest& abandoned) {
  // Form first, as for every request.
  validate_finite_numbers(request, "");
  require_within_limit(
      static_cast<uint64_t>(request.points_m_size()) <= limits_.max_query_points, "points_m",
      std::to_string(request.points_m_size()) + " points exceed the server limit of " +
          std::to_string(limits_.max_query_points));
  ipp::v1::QueryMapResponse response;
  response.mutable_samples()->Reserve(request.points_m_size());
  const auto lock = lock_map("nothing was read", abandoned);
  const auto& tsdf = map_.tsdf();
  for (const auto& p : request.points_m()) {
    // Far beyond the bounds nothing is mapped, and voxel indices overflow.
    if (!within_reach(p, description_.bounds(), limits_.max_map_extent_m)) {
      response.add_samples()->set_state(ipp::v1::VOXEL_STATE_UNKNOWN);
      continue;
    }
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

// Exports hold the map only while they copy out of it (the mesh: the blocks
// that changed, then the mesh; an OctoMap converted from the TSDF: the
// obstacle states), not while they mesh, build or write their files, so that
// frames do not wait for those. An OctoMap layer is written out held.
std::string Session::mesh_ply(const map::StopRequest& abandoned) {
  const map::StopRequest stop = until_ended(abandoned);
  // One mesh export at a time: another would assemble the mesh before this
  // one stored the blocks it took.
  std::unique_lock meshing(mesh_mutex_, std::defer_lock);
  while (!meshing.try_lock_for(kLockWaitPoll)) {
    if (stop()) throw export_stopped("mesh");
  }
  map::MeshJob job = [&] {
    const auto lock = lock_map("no mesh was sent", abandoned);
    return map_.take_mesh_job();
  }();
  map::MeshLayer::run(job, stop);
  std::optional<map::Mesh> mesh;
  {
    // However long the map is busy and whether or not the export is still
    // wanted: the blocks the job took are the map's to mesh again only once
    // it is stored.
    std::lock_guard lock(map_mutex_);
    mesh = map_.finish_mesh(std::move(job));
  }
  if (!mesh || ended()) throw export_stopped("mesh");
  return map::to_binary_ply(*mesh);
}

std::string Session::occupancy_map(ipp::v1::OccupancyFormat format,
                                   const map::StopRequest& abandoned) {
  const auto file_format = format == ipp::v1::OCCUPANCY_FORMAT_OCTOMAP_OT
                               ? map::OctomapFormat::kFull
                               : map::OctomapFormat::kBinary;
  std::optional<map::ObstacleSnapshot> obstacles;
  {
    const auto lock = lock_map("no OctoMap was sent", abandoned);
    if (map_.occupancy() != nullptr) return map_.occupancy()->serialise(file_format);
    obstacles.emplace(map_.tsdf());
  }
  const auto layer = map::OccupancyLayer::from_obstacles(*obstacles, until_ended(abandoned));
  if (!layer) throw export_stopped("OctoMap");
  return layer->serialise(file_format);
}

map::StopRequest Session::until_ended(const map::StopRequest& abandoned) const {
  return [this, abandoned] { return ended() || map::stop_requested(abandoned); };
}

RequestError Session::export_stopped(const std::string& file) const {
  if (ended()) return ended_error("no " + file + " was sent");
  return RequestError(grpc::StatusCode::CANCELLED,
                      "the " + file +
                          " export was given up while the file was made (the client cancelled, "
                          "or the server is shutting down); no file was sent");
}

RequestError Session::ended_error(const std::string& lost) const {
  return RequestError(grpc::StatusCode::NOT_FOUND,
                      "session_id: session " + id_ +
                          " ended (deleted, or made way for another) while this call waited or "
                          "worked; " +
                          lost);
}

std::unique_lock<std::timed_mutex> Session::lock_map(const std::string& lost,
                                                     const map::StopRequest& abandoned) {
  // Ended is ended, however many wait.
  if (ended()) throw ended_error(lost);
  std::unique_lock lock(map_mutex_, std::try_to_lock);
  std::optional<CountedSlot> waiting;
  if (!lock.owns_lock()) {
    waiting.emplace(waiting_calls_, limits_.max_waiting_calls,
                    "session has {} calls waiting for its map (limits.max_waiting_calls); retry "
                    "later");
  }
  while (!lock.owns_lock() && !lock.try_lock_for(kLockWaitPoll)) {
    if (map::stop_requested(abandoned)) {
      throw RequestError(grpc::StatusCode::CANCELLED,
                         "the call was given up while it waited for the map (the client "
                         "cancelled, or its deadline passed); " +
                             lost);
    }
  }
  if (ended()) throw ended_error(lost);
  return lock;
}

ipp::v1::SessionStats Session::stats(const map::StopRequest& abandoned) {
  ipp::v1::SessionStats out;
  out.set_frames_received(frames_received_);
  out.set_frames_integrated(frames_integrated_);
  out.set_frames_duplicate(frames_duplicate_);
  out.set_frames_rejected(frames_rejected_);
  const auto lock = lock_map("no statistics were read", abandoned);
  const auto map_stats = map_.statistics();
  out.set_map_blocks(map_stats.blocks);
  out.set_map_voxels(map_stats.voxels);
  out.set_map_bytes(map_stats.tsdf_bytes + map_stats.distance_field_bytes +
                    map_stats.occupancy_bytes);
  (*out.mutable_counters())["distance_field_blocks"] = map_.distance_field().block_count();
  (*out.mutable_counters())["sequence_intervals"] = sequences_.interval_count();
  (*out.mutable_counters())["sequence_gaps_forgotten"] = sequences_.gaps_forgotten();
  (*out.mutable_counters())["trajectory_answers_repeated"] = answers_repeated_;
  add_stage_timings(map_.timings(), out);
  if (planner_) {
    out.set_tree_size(static_cast<uint32_t>(planner_->tree().size()));
    for (const auto& [name, count] : planner_->counters()) (*out.mutable_counters())[name] = count;
    add_stage_timings(planner_->timings(), out);
  }
  return out;
}

ipp::v1::NextTrajectoryResponse Session::next_trajectory(
    const ipp::v1::NextTrajectoryRequest& request, const planning::Planner::Abandoned& abandoned) {
  const bool lock_step = description_.mode() == ipp::v1::PLANNING_MODE_LOCK_STEP;
  const auto& budget = request.budget();
  if (lock_step) {
    require_field(
        request.has_budget() && budget.kind_case() != ipp::v1::PlanningBudget::KIND_NOT_SET,
        "budget", "required in lock-step mode (expansions or cpu_time_ms)");
    if (budget.kind_case() == ipp::v1::PlanningBudget::kExpansions) {
      require_within_limit(
          budget.expansions() <= limits_.max_budget_expansions, "budget.expansions",
          "exceeds the server limit of " + std::to_string(limits_.max_budget_expansions));
    } else {
      require_field(std::isfinite(budget.cpu_time_ms()) && budget.cpu_time_ms() >= 0.0,
                    "budget.cpu_time_ms", "must be a finite number >= 0");
      require_within_limit(
          budget.cpu_time_ms() <= limits_.max_budget_cpu_ms, "budget.cpu_time_ms",
          "exceeds the server limit of " + format_number(limits_.max_budget_cpu_ms) + " ms");
    }
  } else {
    require_field(!request.has_budget(), "budget", "must be unset in real-time mode");
  }
  // Not idle while it waits for the lock or spends its budget: the session
  // is in use, and must not make way for another (SessionRegistry).
  struct UnderWay {
    explicit UnderWay(Session& session) : session(session) { ++session.budgets_under_way_; }
    ~UnderWay() {
      session.touch();
      --session.budgets_under_way_;
    }
    UnderWay(const UnderWay&) = delete;
    UnderWay& operator=(const UnderWay&) = delete;
    Session& session;
  } under_way(*this);
  const auto lock = lock_map("no segment was handed out", abandoned);
  const uint64_t number = request.request_number();
  if (number != 0 && number < last_request_number_) {
    throw RequestError(grpc::StatusCode::FAILED_PRECONDITION,
                       "request_number: " + std::to_string(number) +
                           " is below that of the last request answered, " +
                           std::to_string(last_request_number_));
  }
  if (number != 0 && number == last_request_number_) {
    ++answers_repeated_;
    return last_answer_;
  }
  auto answer = plan_next_locked(request, abandoned, lock_step);
  if (number != 0) {
    last_request_number_ = number;
    last_answer_ = answer;
  }
  return answer;
}

ipp::v1::NextTrajectoryResponse Session::plan_next_locked(
    const ipp::v1::NextTrajectoryRequest& request, const planning::Planner::Abandoned& abandoned,
    bool lock_step) {
  const auto& budget = request.budget();
  const auto ended_now = [this] { return ended_error("no segment was handed out"); };
  if (ended()) throw ended_now();
  if (!latest_pose_) {
    throw RequestError(grpc::StatusCode::FAILED_PRECONDITION,
                       "session_id: no frame integrated yet; the planner needs a pose and a map");
  }
  if (!worker_failure_.empty()) {
    throw RequestError(grpc::StatusCode::INTERNAL,
                       "the session's planning worker stopped: " + worker_failure_);
  }
  auto& planner = planner_locked();
  if (lock_step) {
    planner.update();
    map_changed_ = false;
    // In the CPU time of this thread, which other work on the machine
    // leaves as it is.
    constexpr auto kCpu = planning::BudgetClock::kThreadCpu;
    const planning::Planner::Abandoned stop = until_ended(abandoned);
    if (budget.kind_case() == ipp::v1::PlanningBudget::kExpansions) {
      // Bounded in time as well: a unit's cost grows with the configuration.
      planner.expand(
          static_cast<int>(budget.expansions()),
          std::chrono::microseconds(static_cast<int64_t>(limits_.max_budget_cpu_ms * 1e3)), kCpu,
          stop);
    } else {
      planner.expand_for(
          std::chrono::microseconds(static_cast<int64_t>(budget.cpu_time_ms() * 1e3)), kCpu, stop);
    }
    // Nobody takes the segment: the root stays where it is.
    if (ended()) throw ended_now();
    if (map::stop_requested(abandoned)) {
      throw RequestError(grpc::StatusCode::CANCELLED,
                         "the call was given up while its budget was spent (the server shutting "
                         "down, or an unnumbered request cancelled); no segment was handed out");
    }
  }
  const planning::Segment segment = planner.next();
  tree_size_ = static_cast<uint32_t>(planner.tree().size());
  ipp::v1::NextTrajectoryResponse response;
  for (const auto& sample : segment.samples) {
    auto* point = response.add_points();
    point->set_time_from_start_s(sample.time_s);
    *point->mutable_position_m() = to_proto(sample.position);
    point->set_yaw_rad(std::remainder(sample.yaw, 2.0 * std::numbers::pi));
    *point->mutable_velocity_mps() = to_proto(sample.velocity);
    point->set_yaw_rate_radps(sample.yaw_rate);
  }
  response.set_reason(to_proto(segment.reason));
  response.set_gain(segment.gain);
  response.set_cost(segment.cost);
  response.set_value(segment.value);
  response.set_node_id(segment.node);
  return response;
}

ipp::v1::GetTreeResponse Session::tree(const map::StopRequest& abandoned) {
  ipp::v1::GetTreeResponse response;
  const auto lock = lock_map("no tree was read", abandoned);
  if (!planner_) return response;
  const auto& tree = planner_->tree();
  // Refused before it is built: gRPC would refuse to send it, naming nothing.
  if (tree.size() * kMaxTreeNodeBytes > limits_.max_message_bytes) {
    throw RequestError(
        grpc::StatusCode::RESOURCE_EXHAUSTED,
        fmt::format("GetTree: the tree's {} nodes take up to {} bytes, over the server's "
                    "max_message_bytes ({}); lower config.planner.max_tree_nodes",
                    tree.size(), tree.size() * kMaxTreeNodeBytes, limits_.max_message_bytes));
  }
  response.set_root_id(tree.root());
  for (const planning::NodeId id : tree.breadth_first()) {
    const auto& node = tree.node(id);
    auto* out = response.add_nodes();
    out->set_node_id(id);
    out->set_parent_id(node.parent == planning::kNoNode ? 0 : node.parent);
    *out->mutable_position_m() = to_proto(node.pose.position);
    out->set_yaw_rad(node.pose.yaw);
    out->set_gain(node.gain);
    out->set_cost(node.cost);
    out->set_value(node.value);
  }
  return response;
}

}  // namespace ipp::service
