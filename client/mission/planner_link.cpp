#include "planner_link.h"

#include <fmt/format.h>

#include <algorithm>
#include <iostream>

#include "calls/stall_watchdog.h"

namespace ipp::client {
namespace {

// Points per QueryMap call at most: well inside the server's default limits
// on points and message size.
constexpr std::size_t kQueryBatch = 100000;

// Throws why a frame stream ended with `status`.
[[noreturn]] void fail_with(const grpc::Status& status) {
  check_status(status, "StreamFrames");
  throw CommandError("StreamFrames: the server closed the frame stream");
}

}  // namespace

PlannerLink::PlannerLink(const ClientOptions& options) : calls_(options) {}

PlannerLink::~PlannerLink() {
  try {
    close();
  } catch (const std::exception&) {
    // Best effort: the server may already be gone.
  }
}

const ipp::v1::Session& PlannerLink::create_session(const ipp::v1::CreateSessionRequest& request) {
  session_ = calls_.create_session(request);
  resume_stream();
  return session_;
}

void PlannerLink::resume_stream() {
  stream_context_ = make_stream_context(calls_.options());
  stream_stalled_ = false;
  stream_ = calls_.stub().StreamFrames(stream_context_.get());
  const auto watchdog = stream_watchdog();
  for (const auto& frame : unacknowledged_) {
    if (!stream_->Write(frame)) fail_stream();
    watchdog->progressed();
  }
}

double PlannerLink::stream_stall_s() const {
  return std::max(calls_.options().timeout_s, kKeepaliveNotices_ms / 1000.0);
}

std::unique_ptr<proto::StallWatchdog> PlannerLink::stream_watchdog() {
  return std::make_unique<proto::StallWatchdog>(
      [this, context = stream_context_.get()] {
        stream_stalled_ = true;
        context->TryCancel();
      },
      std::chrono::duration<double>(stream_stall_s()));
}

grpc::Status PlannerLink::as_stall(const grpc::Status& status) const {
  if (status.ok() || !stream_stalled_) return status;
  const bool floored = stream_stall_s() > calls_.options().timeout_s;
  return {grpc::StatusCode::DEADLINE_EXCEEDED,
          fmt::format("the server took no frame and acknowledged none for {} s ({}); {} frames "
                      "unacknowledged",
                      stream_stall_s(),
                      floored ? "what keepalive may take to find a silent link, more than "
                                "--timeout-s"
                              : "--timeout-s",
                      unacknowledged_.size())};
}

void PlannerLink::fail_stream() {
  fail_with(as_stall(end_stream()));
}

void PlannerLink::reopen_or_fail() {
  const grpc::Status status = as_stall(end_stream());
  if (status.error_code() != grpc::StatusCode::CANCELLED || reopened_since_ack_) fail_with(status);
  std::cerr << fmt::format(
      "warning: the server cancelled the frame stream (idle longer than its "
      "limits.frame_stream_idle_s?); opening a new one for {} unacknowledged frames\n",
      unacknowledged_.size());
  reopened_since_ack_ = true;
  resume_stream();
}

grpc::Status PlannerLink::end_stream() {
  // A server that stops answering must not hold the end of the stream
  // either (a close waits for the acks on their way).
  const auto watchdog = stream_watchdog();
  stream_->WritesDone();
  ipp::v1::FrameAck ack;
  // Acks still on their way count. A refused frame stays unacknowledged:
  // sent again, it is refused again and reported (or integrated, if what
  // refused it has passed).
  bool refused = false;
  while (stream_->Read(&ack)) {
    watchdog->progressed();
    refused = refused || ack.outcome() == ipp::v1::FRAME_OUTCOME_REJECTED;
    if (!refused && !unacknowledged_.empty()) {
      unacknowledged_.pop_front();
      reopened_since_ack_ = false;
    }
  }
  const auto status = stream_->Finish();
  stream_.reset();
  return status;
}

void PlannerLink::send_frame(ipp::v1::SensorFrame frame) {
  frame.set_session_id(session_.session_id());
  unacknowledged_.push_back(std::move(frame));
  calls_.recovery().run([&] {
    if (!stream_) {
      resume_stream();
      return;
    }
    auto watchdog = stream_watchdog();
    if (!stream_->Write(unacknowledged_.back())) {
      // Before the stream it watches goes.
      watchdog.reset();
      reopen_or_fail();
    }
  });
}

void PlannerLink::wait_for_acks() {
  calls_.recovery().run([&] {
    if (!stream_) resume_stream();
    auto watchdog = stream_watchdog();
    ipp::v1::FrameAck ack;
    while (!unacknowledged_.empty()) {
      if (!stream_->Read(&ack)) {
        watchdog.reset();
        reopen_or_fail();
        watchdog = stream_watchdog();
        continue;
      }
      watchdog->progressed();
      // One ack per frame, in order.
      unacknowledged_.pop_front();
      reopened_since_ack_ = false;
      if (ack.outcome() == ipp::v1::FRAME_OUTCOME_REJECTED) {
        throw CommandError(
            "StreamFrames: frame " + std::to_string(ack.sequence_number()) + " rejected (" +
            status_code_name(static_cast<grpc::StatusCode>(ack.code())) + "): " + ack.message());
      }
    }
  });
}

ipp::v1::NextTrajectoryResponse PlannerLink::next_trajectory(std::optional<uint32_t> expansions) {
  ipp::v1::NextTrajectoryRequest request;
  request.set_session_id(session_.session_id());
  if (expansions) request.mutable_budget()->set_expansions(*expansions);
  request.set_request_number(next_request_number_++);
  return calls_.recovery().run([&] {
    ipp::v1::NextTrajectoryResponse response;
    // However long the server may plan, as it says.
    const auto context =
        make_context(calls_.options(), expansions ? session_.max_budget_cpu_ms() / 1000.0 : 0.0);
    check_status(calls_.stub().NextTrajectory(context.get(), request, &response), "NextTrajectory");
    return response;
  });
}

std::vector<sim::MapSample> PlannerLink::query(const std::vector<Eigen::Vector3d>& points) {
  std::vector<sim::MapSample> samples;
  samples.reserve(points.size());
  // A server that states no limit (one older than the field) has the default.
  const std::size_t stated = session_.max_query_points();
  const std::size_t batch = stated > 0 ? std::min(stated, kQueryBatch) : kQueryBatch;
  for (std::size_t begin = 0; begin < points.size(); begin += batch) {
    const std::size_t end = std::min(points.size(), begin + batch);
    ipp::v1::QueryMapRequest request;
    request.set_session_id(session_.session_id());
    for (std::size_t i = begin; i < end; ++i) {
      auto* p = request.add_points_m();
      p->set_x(points[i].x());
      p->set_y(points[i].y());
      p->set_z(points[i].z());
    }
    const auto response = calls_.query(request);
    if (static_cast<std::size_t>(response.samples_size()) != end - begin) {
      throw std::runtime_error("QueryMap answered " + std::to_string(response.samples_size()) +
                               " samples for " + std::to_string(end - begin) + " points");
    }
    for (const auto& s : response.samples()) {
      samples.push_back(
          {s.state() == ipp::v1::VOXEL_STATE_FREE || s.state() == ipp::v1::VOXEL_STATE_OCCUPIED,
           s.interpolated(), s.distance_m()});
    }
  }
  return samples;
}

ipp::v1::SessionStats PlannerLink::stats() {
  return calls_.stats(session_.session_id());
}

ipp::v1::GetTreeResponse PlannerLink::tree() {
  return calls_.tree(session_.session_id());
}

void PlannerLink::download_mesh(const std::string& path) {
  // After an interruption too, what the mission mapped is among its results.
  calls_.download_mesh(session_.session_id(), path, OnSignal::kFinish);
}

void PlannerLink::download_occupancy_map(const std::string& path) {
  calls_.download_occupancy_map(session_.session_id(), ipp::v1::OCCUPANCY_FORMAT_OCTOMAP_BT, path,
                                OnSignal::kFinish);
}

void PlannerLink::close() {
  if (stream_) {
    const auto status = end_stream();
    // With every frame acknowledged, how the stream ends loses nothing.
    if (!unacknowledged_.empty()) check_status(as_stall(status), "StreamFrames");
  }
  if (session_.session_id().empty()) return;
  const std::string id = session_.session_id();
  session_.clear_session_id();
  calls_.delete_session(id);
}

}  // namespace ipp::client
