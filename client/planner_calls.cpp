#include "planner_calls.h"

#include <fmt/format.h>

#include <random>

#include "file_download.h"

namespace ipp::client {

PlannerCalls::PlannerCalls(const ClientOptions& options)
    : options_(options),
      channel_(open_channel(options)),
      stub_(ipp::v1::PlannerService::NewStub(channel_)),
      // Without a server named, the CLI's default is this machine's, which
      // does not come back while a command waits for it.
      recovery_(options.server.empty() ? 0.0 : options.reconnect_s, channel_) {}

template <typename Request, typename Response>
Response PlannerCalls::unary(grpc::Status (Stub::*method)(grpc::ClientContext*, const Request&,
                                                          Response*),
                             const Request& request, const char* rpc) {
  return recovery_.run([&] {
    Response response;
    check_status(((*stub_).*method)(make_context(options_).get(), request, &response), rpc);
    return response;
  });
}

template <typename Request>
std::size_t PlannerCalls::download(std::unique_ptr<grpc::ClientReader<ipp::v1::FileChunk>> (
                                       Stub::*method)(grpc::ClientContext*, const Request&),
                                   const Request& request, const std::string& path, const char* rpc,
                                   OnSignal on_signal) {
  return recovery_.run([&] {
    const auto context = make_stream_context(options_);
    const CallInterruption interruption(*context, on_signal);
    proto::StallWatchdog stall([&context] { context->TryCancel(); },
                               std::chrono::duration<double>(options_.timeout_s));
    return save_stream(*((*stub_).*method)(context.get(), request), path, rpc, interruption, stall);
  });
}

ipp::v1::Session PlannerCalls::create_session(ipp::v1::CreateSessionRequest request) {
  if (request.request_id().empty()) {
    // Not part of any planning run: it need only differ from other clients'.
    std::random_device entropy;
    request.set_request_id(fmt::format("create-{:08x}{:08x}", entropy(), entropy()));
  }
  try {
    return unary(&Stub::CreateSession, request, "CreateSession");
  } catch (const RpcError& error) {
    // An attempt whose answer was lost may have created it.
    if (error.code() != grpc::StatusCode::UNAVAILABLE &&
        error.code() != grpc::StatusCode::DEADLINE_EXCEEDED) {
      throw;
    }
    throw RpcError(error, " (if the server created the session, it lists it with request_id " +
                              request.request_id() + ")");
  }
}

ipp::v1::Session PlannerCalls::get_session(const std::string& session_id) {
  ipp::v1::GetSessionRequest request;
  request.set_session_id(session_id);
  return unary(&Stub::GetSession, request, "GetSession");
}

ipp::v1::ListSessionsResponse PlannerCalls::list_sessions(const std::string& vehicle_id) {
  ipp::v1::ListSessionsRequest request;
  request.set_vehicle_id(vehicle_id);
  return unary(&Stub::ListSessions, request, "ListSessions");
}

ipp::v1::SessionStats PlannerCalls::stats(const std::string& session_id) {
  ipp::v1::GetStatsRequest request;
  request.set_session_id(session_id);
  return unary(&Stub::GetStats, request, "GetStats");
}

ipp::v1::QueryMapResponse PlannerCalls::query(const ipp::v1::QueryMapRequest& request) {
  return unary(&Stub::QueryMap, request, "QueryMap");
}

ipp::v1::GetTreeResponse PlannerCalls::tree(const std::string& session_id) {
  ipp::v1::GetTreeRequest request;
  request.set_session_id(session_id);
  return unary(&Stub::GetTree, request, "GetTree");
}

std::size_t PlannerCalls::download_mesh(const std::string& session_id, const std::string& path,
                                        OnSignal on_signal) {
  ipp::v1::GetMeshRequest request;
  request.set_session_id(session_id);
  request.set_format(ipp::v1::MESH_FORMAT_PLY_BINARY);
  return download(&Stub::GetMesh, request, path, "GetMesh", on_signal);
}

std::size_t PlannerCalls::download_occupancy_map(const std::string& session_id,
                                                 ipp::v1::OccupancyFormat format,
                                                 const std::string& path, OnSignal on_signal) {
  ipp::v1::GetOccupancyMapRequest request;
  request.set_session_id(session_id);
  request.set_format(format);
  return download(&Stub::GetOccupancyMap, request, path, "GetOccupancyMap", on_signal);
}

bool PlannerCalls::delete_session(const std::string& session_id) {
  ipp::v1::DeleteSessionRequest request;
  request.set_session_id(session_id);
  bool repeated = false;
  bool answered = true;
  recovery_.run([&] {
    ipp::v1::DeleteSessionResponse response;
    const auto status = stub_->DeleteSession(make_context(options_).get(), request, &response);
    if (repeated && status.error_code() == grpc::StatusCode::NOT_FOUND) {
      answered = false;
      return;
    }
    repeated = true;
    check_status(status, "DeleteSession");
  });
  return answered;
}

}  // namespace ipp::client
