#pragma once

#include <atomic>
#include <functional>
#include <memory>

#include "access_tokens.h"
#include "concurrency_limit.h"
#include "ipp/v1/planner_service.grpc.pb.h"
#include "server_limits.h"
#include "session_registry.h"

namespace ipp::service {

// The ipp.v1.PlannerService RPCs over a session registry.
class PlannerService final : public ipp::v1::PlannerService::Service {
 public:
  // Every RPC needs one of `tokens` (if there are any), and reaches only the
  // sessions created with a token of the same client; without tokens, the
  // client is the one its verified certificate names (certificate_client).
  // Health and reflection, other services, need none.
  PlannerService(ServerLimits limits, SessionRegistry& sessions, AccessTokens tokens = {});
  bool tokens_required() const { return tokens_.load()->required(); }
  // Calls from now on need one of `tokens`; calls under way go on.
  void replace_tokens(AccessTokens tokens);

  // While draining, requests that would start or change work answer
  // UNAVAILABLE; reads still work.
  void set_draining(bool draining) { draining_ = draining; }
  bool draining() const { return draining_; }

  grpc::Status CreateSession(grpc::ServerContext*, const ipp::v1::CreateSessionRequest*,
                             ipp::v1::Session*) override;
  grpc::Status GetSession(grpc::ServerContext*, const ipp::v1::GetSessionRequest*,
                          ipp::v1::Session*) override;
  grpc::Status ListSessions(grpc::ServerContext*, const ipp::v1::ListSessionsRequest*,
                            ipp::v1::ListSessionsResponse*) override;
  grpc::Status DeleteSession(grpc::ServerContext*, const ipp::v1::DeleteSessionRequest*,
                             ipp::v1::DeleteSessionResponse*) override;

  grpc::Status IntegrateFrame(grpc::ServerContext*, const ipp::v1::SensorFrame*,
                              ipp::v1::FrameAck*) override;
  grpc::Status StreamFrames(
      grpc::ServerContext*,
      grpc::ServerReaderWriter<ipp::v1::FrameAck, ipp::v1::SensorFrame>*) override;
  grpc::Status NextTrajectory(grpc::ServerContext*, const ipp::v1::NextTrajectoryRequest*,
                              ipp::v1::NextTrajectoryResponse*) override;
  grpc::Status GetTree(grpc::ServerContext*, const ipp::v1::GetTreeRequest*,
                       ipp::v1::GetTreeResponse*) override;
  grpc::Status QueryMap(grpc::ServerContext*, const ipp::v1::QueryMapRequest*,
                        ipp::v1::QueryMapResponse*) override;
  grpc::Status GetMesh(grpc::ServerContext*, const ipp::v1::GetMeshRequest*,
                       grpc::ServerWriter<ipp::v1::FileChunk>*) override;
  grpc::Status GetOccupancyMap(grpc::ServerContext*, const ipp::v1::GetOccupancyMapRequest*,
                               grpc::ServerWriter<ipp::v1::FileChunk>*) override;
  grpc::Status GetStats(grpc::ServerContext*, const ipp::v1::GetStatsRequest*,
                        ipp::v1::SessionStats*) override;

 private:
  // Runs an RPC body, given the client's name, once the call's token is
  // accepted, turning RequestError into its status and anything else into
  // INTERNAL, so that no exception escapes into gRPC.
  template <typename Body>
  grpc::Status serve(const grpc::ServerContext* context, const char* rpc, Body&& body) const;
  void reject_while_draining(const char* rpc) const;
  // Validates the id; throws RequestError: NOT_FOUND for unknown sessions,
  // PERMISSION_DENIED for sessions another client created.
  std::shared_ptr<Session> session_for(const std::string& session_id,
                                       const std::string& client) const;
  // A file of a session, made until the call is abandoned.
  using ExportFile = std::function<std::string(Session&, const map::StopRequest& abandoned)>;
  // Makes a file of the session in one of the export slots (UNAVAILABLE
  // when none is free) and streams it.
  void stream_export(const char* rpc, std::shared_ptr<Session> session, const ExportFile& make_file,
                     grpc::ServerContext& context, grpc::ServerWriter<ipp::v1::FileChunk>& writer);
  // Cancels the call once a chunk has taken over limits.export_stall_s to
  // get through to the client.
  void write_chunks(const std::string& bytes, grpc::ServerContext& context,
                    grpc::ServerWriter<ipp::v1::FileChunk>& writer) const;

  const ServerLimits limits_;
  SessionRegistry& sessions_;
  std::atomic<std::shared_ptr<const AccessTokens>> tokens_;
  std::atomic<bool> draining_{false};
  ConcurrencyLimit exports_;
  ConcurrencyLimit frame_streams_;
};

}  // namespace ipp::service
