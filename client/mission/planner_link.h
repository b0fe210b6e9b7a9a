#pragma once

#include <Eigen/Core>
#include <atomic>
#include <deque>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "calls/stall_watchdog.h"
#include "connection.h"
#include "ipp/v1/planner_service.grpc.pb.h"
#include "planner_calls.h"
#include "sim_backend/evaluation.h"

namespace ipp::client {

// The vehicle's side of one planning session: frames go up one long-lived
// StreamFrames call (the server integrates while the vehicle renders the
// next), everything else is a unary call with a deadline. Every failure is
// a CommandError naming the RPC and the server's status.
//
// Outages of the link to a named server up to options.reconnect_s are
// ridden out (see LinkRecovery): frames are kept until acknowledged and sent
// again on a new stream (the server ignores the ones it integrated already),
// each NextTrajectory carries a number that lets the server recognise it
// asked again, and the other calls are PlannerCalls'. A server that stays
// connected but takes no frame, or acknowledges none, for options.timeout_s
// (and no less than keepalive takes to find a silent link) fails the frame
// stream with DEADLINE_EXCEEDED (not ridden out: the link is up). A stream
// the server cancels (one silent too long for it, while the vehicle waited
// for a long plan, say) is replaced by a new one, once until a frame is
// acknowledged again.
class PlannerLink {
 public:
  explicit PlannerLink(const ClientOptions& options);
  ~PlannerLink();
  PlannerLink(const PlannerLink&) = delete;
  PlannerLink& operator=(const PlannerLink&) = delete;

  const ipp::v1::Session& create_session(const ipp::v1::CreateSessionRequest& request);
  const ipp::v1::Session& session() const { return session_; }

  void send_frame(ipp::v1::SensorFrame frame);
  // Blocks until the server has acknowledged every frame sent; a rejected
  // frame is an error (the simulator never sends a bad one).
  void wait_for_acks();
  // Outages of the link ridden out so far.
  int recoveries() const { return calls_.recoveries(); }

  // Lock-step with an expansion budget, real-time without one.
  ipp::v1::NextTrajectoryResponse next_trajectory(std::optional<uint32_t> expansions);
  // The map at `points`, in calls of at most the points the server states
  // it takes.
  std::vector<sim::MapSample> query(const std::vector<Eigen::Vector3d>& points);
  ipp::v1::SessionStats stats();
  ipp::v1::GetTreeResponse tree();
  void download_mesh(const std::string& path);
  void download_occupancy_map(const std::string& path);
  // Closes the frame stream and deletes the session.
  void close();

 private:
  // Opens a frame stream and sends it every frame not acknowledged yet.
  void resume_stream();
  // Cancels the frame stream once it has made no progress for
  // stream_stall_s(); one per blocking stretch, since the stream idles
  // between them.
  std::unique_ptr<proto::StallWatchdog> stream_watchdog();
  double stream_stall_s() const;
  // A stream's status, DEADLINE_EXCEEDED saying so if a watchdog ended it.
  grpc::Status as_stall(const grpc::Status& status) const;
  // Ends a stream that failed and throws why.
  [[noreturn]] void fail_stream();
  // Ends a stream that failed; one the server cancelled (as it does one
  // silent for its limits.frame_stream_idle_s) is replaced by a new stream,
  // once until a frame is acknowledged again, else throws why.
  void reopen_or_fail();
  grpc::Status end_stream();

  PlannerCalls calls_;
  ipp::v1::Session session_;
  std::unique_ptr<grpc::ClientContext> stream_context_;
  // Set by a watchdog that cancelled the stream.
  std::atomic<bool> stream_stalled_ = false;
  // A stream the server cancelled was replaced, and no ack came since.
  bool reopened_since_ack_ = false;
  std::unique_ptr<grpc::ClientReaderWriter<ipp::v1::SensorFrame, ipp::v1::FrameAck>> stream_;
  // Sent and not acknowledged, oldest first.
  std::deque<ipp::v1::SensorFrame> unacknowledged_;
  uint64_t next_request_number_ = 1;
};

}  // namespace ipp::client
