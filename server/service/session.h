#pragma once

#include <atomic>
#include <mutex>
#include <string>

#include "ipp/v1/mapping.pb.h"
#include "ipp/v1/sensing.pb.h"
#include "ipp/v1/session.pb.h"
#include "ipp/v1/stats.pb.h"
#include "map/volumetric_map.h"
#include "sequence_tracker.h"
#include "server_limits.h"

namespace ipp::service {

// One vehicle's planning session: what it was created with and its map.
// Thread-safe; map access is serialised, and at most
// limits.max_pending_frames frames wait for it at once.
class Session {
 public:
  Session(ipp::v1::Session description, const ServerLimits& limits);

  const std::string& id() const { return id_; }
  const std::string& vehicle_id() const { return vehicle_id_; }
  ipp::v1::Session describe() const;

  // Validates and integrates a frame; a frame whose sequence number was
  // integrated before is acknowledged as a duplicate and ignored. Throws
  // RequestError for invalid frames (nothing changes) and RESOURCE_EXHAUSTED
  // when too many frames are waiting.
  ipp::v1::FrameAck integrate(const ipp::v1::SensorFrame& frame);
  // Counts a frame rejected before it reached integrate().
  void count_rejected() { ++frames_rejected_; }

  ipp::v1::QueryMapResponse query(const ipp::v1::QueryMapRequest& request);
  std::string mesh_ply();
  std::string occupancy_map(ipp::v1::OccupancyFormat format);
  ipp::v1::SessionStats stats();

 private:
  const std::string id_;
  const std::string vehicle_id_;
  const ipp::v1::Session description_;
  const ServerLimits limits_;

  std::mutex map_mutex_;
  map::VolumetricMap map_;
  SequenceTracker sequences_;
  bool cleared_start_ = false;

  std::atomic<uint32_t> pending_frames_{0};
  std::atomic<uint64_t> frames_received_{0};
  std::atomic<uint64_t> frames_integrated_{0};
  std::atomic<uint64_t> frames_duplicate_{0};
  std::atomic<uint64_t> frames_rejected_{0};
};

}  // namespace ipp::service
