#include "planner_link.h"

#include <chrono>

#include "file_download.h"

namespace ipp::client {
namespace {

// Points per QueryMap call: well inside the server's default limits on
// points and message size.
constexpr std::size_t kQueryBatch = 100000;

// How long a server at its default limits may spend on a lock-step budget
// (max_budget_cpu_ms) before it answers.
constexpr double kServerBudgetLimit_s = 60.0;

}  // namespace

PlannerLink::PlannerLink(const ClientOptions& options)
    : options_(options), stub_(ipp::v1::PlannerService::NewStub(open_channel(options))) {}

PlannerLink::~PlannerLink() {
  try {
    close();
  } catch (const std::exception&) {
    // Best effort: the server may already be gone.
  }
}

const ipp::v1::Session& PlannerLink::create_session(const ipp::v1::CreateSessionRequest& request) {
  check_status(stub_->CreateSession(make_context(options_).get(), request, &session_),
               "CreateSession");
  open_stream();
  return session_;
}

void PlannerLink::open_stream() {
  stream_context_ = std::make_unique<grpc::ClientContext>();
  stream_ = stub_->StreamFrames(stream_context_.get());
}

void PlannerLink::send_frame(ipp::v1::SensorFrame frame) {
  frame.set_session_id(session_.session_id());
  if (!stream_->Write(frame)) {
    close_stream();
    throw CommandError("StreamFrames: the server closed the frame stream");
  }
  ++frames_sent_;
}

void PlannerLink::wait_for_acks() {
  ipp::v1::FrameAck ack;
  while (frames_acknowledged_ < frames_sent_) {
    if (!stream_->Read(&ack)) {
      close_stream();
      throw CommandError("StreamFrames: the stream ended before every frame was acknowledged");
    }
    ++frames_acknowledged_;
    if (ack.outcome() == ipp::v1::FRAME_OUTCOME_REJECTED) {
      throw CommandError("StreamFrames: frame " + std::to_string(ack.sequence_number()) +
                         " rejected: " + ack.message());
    }
  }
}

void PlannerLink::close_stream() {
  if (!stream_) return;
  stream_->WritesDone();
  ipp::v1::FrameAck ack;
  while (stream_->Read(&ack)) {
  }
  const auto status = stream_->Finish();
  stream_.reset();
  check_status(status, "StreamFrames");
}

ipp::v1::NextTrajectoryResponse PlannerLink::next_trajectory(std::optional<uint32_t> expansions) {
  ipp::v1::NextTrajectoryRequest request;
  request.set_session_id(session_.session_id());
  if (expansions) request.mutable_budget()->set_expansions(*expansions);
  ipp::v1::NextTrajectoryResponse response;
  const auto context = make_context(options_, expansions ? kServerBudgetLimit_s : 0.0);
  check_status(stub_->NextTrajectory(context.get(), request, &response), "NextTrajectory");
  return response;
}

std::vector<sim::MapSample> PlannerLink::query(const std::vector<Eigen::Vector3d>& points) {
  std::vector<sim::MapSample> samples;
  samples.reserve(points.size());
  for (std::size_t begin = 0; begin < points.size(); begin += kQueryBatch) {
    const std::size_t end = std::min(points.size(), begin + kQueryBatch);
    ipp::v1::QueryMapRequest request;
    request.set_session_id(session_.session_id());
    for (std::size_t i = begin; i < end; ++i) {
      auto* p = request.add_points_m();
      p->set_x(points[i].x());
      p->set_y(points[i].y());
      p->set_z(points[i].z());
    }
    ipp::v1::QueryMapResponse response;
    check_status(stub_->QueryMap(make_context(options_).get(), request, &response), "QueryMap");
    for (const auto& s : response.samples()) {
      samples.push_back(
          {s.state() == ipp::v1::VOXEL_STATE_FREE || s.state() == ipp::v1::VOXEL_STATE_OCCUPIED,
           s.interpolated(), s.distance_m()});
    }
  }
  return samples;
}

ipp::v1::SessionStats PlannerLink::stats() {
  ipp::v1::GetStatsRequest request;
  request.set_session_id(session_.session_id());
  ipp::v1::SessionStats stats;
  check_status(stub_->GetStats(make_context(options_).get(), request, &stats), "GetStats");
  return stats;
}

ipp::v1::GetTreeResponse PlannerLink::tree() {
  ipp::v1::GetTreeRequest request;
  request.set_session_id(session_.session_id());
  ipp::v1::GetTreeResponse tree;
  check_status(stub_->GetTree(make_context(options_).get(), request, &tree), "GetTree");
  return tree;
}

void PlannerLink::download_mesh(const std::string& path) {
  ipp::v1::GetMeshRequest request;
  request.set_session_id(session_.session_id());
  const auto context = make_context(options_);
  const auto reader = stub_->GetMesh(context.get(), request);
  save_stream(*reader, path, "GetMesh");
}

void PlannerLink::download_occupancy_map(const std::string& path) {
  ipp::v1::GetOccupancyMapRequest request;
  request.set_session_id(session_.session_id());
  request.set_format(ipp::v1::OCCUPANCY_FORMAT_OCTOMAP_BT);
  const auto context = make_context(options_);
  const auto reader = stub_->GetOccupancyMap(context.get(), request);
  save_stream(*reader, path, "GetOccupancyMap");
}

void PlannerLink::close() {
  close_stream();
  if (session_.session_id().empty()) return;
  ipp::v1::DeleteSessionRequest request;
  request.set_session_id(session_.session_id());
  ipp::v1::DeleteSessionResponse response;
  const auto status = stub_->DeleteSession(make_context(options_).get(), request, &response);
  session_.clear_session_id();
  check_status(status, "DeleteSession");
}

}  // namespace ipp::client
