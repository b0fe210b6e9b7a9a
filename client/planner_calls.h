#pragma once

#include <cstddef>
#include <memory>
#include <string>

#include "call_interruption.h"
#include "connection.h"
#include "ipp/v1/planner_service.grpc.pb.h"
#include "link_recovery.h"

namespace ipp::client {

// The PlannerService calls that are safe to make twice (all but the frame
// stream and NextTrajectory, which PlannerLink makes so), each riding out
// outages of the link up to options.reconnect_s (see LinkRecovery) when
// options.server names the server, for missions and the CLI's commands
// alike. Every failure is a CommandError naming the RPC and the server's
// status.
class PlannerCalls {
 public:
  explicit PlannerCalls(const ClientOptions& options);

  // With a request_id (a random one when the request has none), so that
  // the server answers a repeat with the session the first attempt created.
  ipp::v1::Session create_session(ipp::v1::CreateSessionRequest request);
  ipp::v1::Session get_session(const std::string& session_id);
  ipp::v1::ListSessionsResponse list_sessions(const std::string& vehicle_id);
  ipp::v1::SessionStats stats(const std::string& session_id);
  ipp::v1::QueryMapResponse query(const ipp::v1::QueryMapRequest& request);
  ipp::v1::GetTreeResponse tree(const std::string& session_id);
  // Binary PLY and OctoMap files at `path` (see save_stream); their sizes.
  std::size_t download_mesh(const std::string& session_id, const std::string& path,
                            OnSignal on_signal);
  std::size_t download_occupancy_map(const std::string& session_id, ipp::v1::OccupancyFormat format,
                                     const std::string& path, OnSignal on_signal);
  // NOT_FOUND on a repeat counts as done: an attempt whose answer was lost
  // deleted the session, or something else did; either way it is not left
  // on the server. False then, true when this call's own answer says so.
  bool delete_session(const std::string& session_id);

  const ClientOptions& options() const { return options_; }
  ipp::v1::PlannerService::Stub& stub() { return *stub_; }
  LinkRecovery& recovery() { return recovery_; }
  int recoveries() const { return recovery_.recoveries(); }

 private:
  using Stub = ipp::v1::PlannerService::Stub;
  template <typename Request, typename Response>
  Response unary(grpc::Status (Stub::*method)(grpc::ClientContext*, const Request&, Response*),
                 const Request& request, const char* rpc);
  template <typename Request>
  std::size_t download(std::unique_ptr<grpc::ClientReader<ipp::v1::FileChunk>> (Stub::*method)(
                           grpc::ClientContext*, const Request&),
                       const Request& request, const std::string& path, const char* rpc,
                       OnSignal on_signal);

  ClientOptions options_;
  std::shared_ptr<grpc::Channel> channel_;
  std::unique_ptr<ipp::v1::PlannerService::Stub> stub_;
  LinkRecovery recovery_;
};

}  // namespace ipp::client
