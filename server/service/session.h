#pragma once

#include <atomic>
#include <chrono>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>

#include "ipp/v1/mapping.pb.h"
#include "ipp/v1/planning.pb.h"
#include "ipp/v1/sensing.pb.h"
#include "ipp/v1/session.pb.h"
#include "ipp/v1/stats.pb.h"
#include "map/volumetric_map.h"
#include "planning/planner.h"
#include "request_error.h"
#include "sequence_tracker.h"
#include "server_limits.h"

namespace ipp::service {

// One vehicle's planning session: what it was created with, its map and
// its planner. Thread-safe; map and planner access is serialised, and at most
// limits.max_pending_frames frames wait for it at once. In real-time mode a
// worker thread keeps growing the tree between requests.
class Session {
 public:
  Session(ipp::v1::Session description, const ServerLimits& limits);
  ~Session();
  Session(const Session&) = delete;
  Session& operator=(const Session&) = delete;

  const std::string& id() const { return id_; }
  const std::string& vehicle_id() const { return vehicle_id_; }
  const std::string& client() const { return description_.client(); }
  // What it was created with; describe() adds its state now.
  const ipp::v1::Session& creation() const { return description_; }
  ipp::v1::Session describe() const;

  // A call for the session began (SessionRegistry::get); idle_for() is the
  // time since the latest, or since the session was created, and none while
  // a planning budget is spent or waits to be.
  void touch() { last_call_ticks_ = now_ticks(); }
  std::chrono::steady_clock::duration idle_for() const {
    if (budgets_under_way_ > 0) return {};
    return std::chrono::steady_clock::duration(now_ticks() - last_call_ticks_);
  }
  // The registry let the session go (deleted, or made way for another):
  // a budget under way stops, and calls still to take the lock fail.
  void end() { ended_ = true; }
  bool ended() const { return ended_; }

  // Validates and integrates a frame; a frame whose sequence number was
  // integrated before is acknowledged as a duplicate and ignored. Throws
  // RequestError for invalid frames (nothing changes) and RESOURCE_EXHAUSTED
  // when too many frames are waiting or the frame's view or growth of the map
  // exceeds the block limits (nothing changes either).
  ipp::v1::FrameAck integrate(const ipp::v1::SensorFrame& frame);

  // Calls that read the map wait for it while a budget is spent or a frame
  // integrated; one whose `abandoned` turns true meanwhile (its client
  // cancelled, or its deadline passed) fails with CANCELLED rather than
  // keep a server thread.
  ipp::v1::QueryMapResponse query(const ipp::v1::QueryMapRequest& request,
                                  const map::StopRequest& abandoned = {});
  // Exports, as the file's bytes. `abandoned` is asked now and then while
  // the file is made: where it turns true the export stops with CANCELLED,
  // and where the session ends meanwhile with NOT_FOUND; the map keeps what
  // it had either way.
  std::string mesh_ply(const map::StopRequest& abandoned = {});
  std::string occupancy_map(ipp::v1::OccupancyFormat format,
                            const map::StopRequest& abandoned = {});
  ipp::v1::SessionStats stats(const map::StopRequest& abandoned = {});

  // The next segment: lock-step requests carry the planning budget spent
  // first; real-time ones answer from the tree as it is. FAILED_PRECONDITION
  // before the first frame. A request repeating the number of the last one
  // answered gets its answer again. A lock-step budget stops unfinished once
  // `abandoned` (nobody will take the answer), and the request fails with
  // CANCELLED, or once the session ended, with NOT_FOUND; either way no
  // segment is handed out; likewise while it waits for the map.
  ipp::v1::NextTrajectoryResponse next_trajectory(
      const ipp::v1::NextTrajectoryRequest& request,
      const planning::Planner::Abandoned& abandoned = {});
  // Every node of the tree; RESOURCE_EXHAUSTED when they could not fit one
  // message (at up to kMaxTreeNodeBytes each).
  ipp::v1::GetTreeResponse tree(const map::StopRequest& abandoned = {});

 private:
  static int64_t now_ticks() { return std::chrono::steady_clock::now().time_since_epoch().count(); }

  const std::string id_;
  const std::string vehicle_id_;
  const ipp::v1::Session description_;
  const ServerLimits limits_;
  std::atomic<int64_t> last_call_ticks_{now_ticks()};
  std::atomic<int> budgets_under_way_{0};
  std::atomic<bool> ended_{false};

  // integrate() but for the counting of rejected frames: whatever throws
  // RequestError here is one.
  ipp::v1::FrameAck validate_and_integrate(const ipp::v1::SensorFrame& frame);
  // Throws RESOURCE_EXHAUSTED where the frame's view spans more map blocks
  // than the limit (naming `intrinsics_path`).
  void check_view(const map::DepthFrame& frame, const std::string& intrinsics_path) const;
  // Throws RESOURCE_EXHAUSTED where the frame could grow the map, or the
  // clearing around `body` the distance field, beyond max_map_blocks;
  // map_mutex_ held.
  void check_map_growth(const map::DepthFrame& frame, const Eigen::Vector3d& body) const;
  // The box around the body that a frame clears in the distance field: a
  // sphere of the collision radius, or at the first frame a cylinder of the
  // clearing radius (half its width and height).
  Eigen::Vector3d clearing_half_extent() const;
  // Starts the planner at the latest pose if it has not started yet.
  planning::Planner& planner_locked();
  // next_trajectory() once validated and not a repeat; map_mutex_ held.
  ipp::v1::NextTrajectoryResponse plan_next_locked(const ipp::v1::NextTrajectoryRequest& request,
                                                   const planning::Planner::Abandoned& abandoned,
                                                   bool lock_step);
  void grow_tree_in_background(std::stop_token stop);
  // What a call learns when its session ended while it waited or worked.
  RequestError ended_error(const std::string& lost) const;
  // map_mutex_, for a call that must not act on a session that ended while
  // it waited for it: throws ended_error(lost) then, CANCELLED once
  // `abandoned` while it waits, and RESOURCE_EXHAUSTED when it would wait
  // beside max_waiting_calls others.
  std::unique_lock<std::timed_mutex> lock_map(const std::string& lost,
                                              const map::StopRequest& abandoned);
  // True once the session has ended or `abandoned` says so: when a call's
  // work (a budget, an export) is to stop.
  map::StopRequest until_ended(const map::StopRequest& abandoned) const;
  // The error of an export stopped so.
  RequestError export_stopped(const std::string& file) const;

  std::timed_mutex map_mutex_;
  // Held by a mesh export throughout, map_mutex_ only in its first and last
  // steps (mesh_ply); timed, so that an export waiting for another can stop.
  std::timed_mutex mesh_mutex_;
  map::VolumetricMap map_;
  SequenceTracker sequences_;
  std::optional<planning::Pose4> latest_pose_;
  uint64_t latest_pose_sequence_ = 0;
  std::unique_ptr<planning::Planner> planner_;
  bool map_changed_ = false;
  // Why the real-time worker stopped, if it did.
  std::string worker_failure_;
  std::atomic<uint32_t> tree_size_{0};
  // The last numbered NextTrajectory answered, for a client asking again.
  uint64_t last_request_number_ = 0;
  ipp::v1::NextTrajectoryResponse last_answer_;
  uint64_t answers_repeated_ = 0;

  std::atomic<uint32_t> pending_frames_{0};
  std::atomic<uint32_t> waiting_calls_{0};
  std::atomic<uint64_t> frames_received_{0};
  std::atomic<uint64_t> frames_integrated_{0};
  std::atomic<uint64_t> frames_duplicate_{0};
  std::atomic<uint64_t> frames_rejected_{0};
  // Last, so that it stops before the members it uses go.
  std::jthread worker_;
};

}  // namespace ipp::service
