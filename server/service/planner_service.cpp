#include "planner_service.h"

#include <spdlog/spdlog.h>

#include <chrono>
#include <optional>
#include <string_view>

#include "calls/stall_watchdog.h"
#include "camera_defaults.h"
#include "certificate_client.h"
#include "parsing/request_parse_traits.h"
#include "presets.h"
#include "request_error.h"
#include "request_validation.h"
#include "session_config.h"
#include "session_scales.h"

namespace ipp::service {
namespace {

std::optional<std::string_view> authorization_of(const grpc::ServerContext& context) {
  const auto& metadata = context.client_metadata();
  const auto entry = metadata.find("authorization");
  if (entry == metadata.end()) return std::nullopt;
  return std::string_view(entry->second.data(), entry->second.size());
}

// True once the call's client has gone: it cancelled, or its deadline passed.
map::StopRequest call_given_up(const grpc::ServerContext& context) {
  return [&context] { return context.IsCancelled(); };
}

double unix_now_s() {
  using namespace std::chrono;
  return duration<double>(system_clock::now().time_since_epoch()).count();
}

uint32_t frame_streams_per_client(const ServerLimits& limits) {
  if (limits.max_frame_streams_per_client > 0) return limits.max_frame_streams_per_client;
  const uint32_t sessions =
      limits.max_sessions_per_client > 0 ? limits.max_sessions_per_client : limits.max_sessions;
  return 2 * sessions;
}

}  // namespace

template <typename Body>
grpc::Status PlannerService::serve(const grpc::ServerContext* context, const char* rpc,
                                   Body&& body) const {
  std::string client;
  try {
    const auto tokens = tokens_.load();
    client = tokens->required() ? tokens->authenticate(authorization_of(*context), rpc)
                                : certificate_client(*context->auth_context(), rpc);
  } catch (const RequestError& e) {
    // Who was turned away and why, never with the token they sent.
    spdlog::warn("{} from {} refused: {}", rpc, context->peer(), e.what());
    return e.status();
  }
  try {
    body(client);
    return grpc::Status::OK;
  } catch (const RequestError& e) {
    spdlog::debug("{} rejected: {}", rpc, e.what());
    return e.status();
  } catch (const std::exception& e) {
    spdlog::error("{} failed: {}", rpc, e.what());
    return {grpc::StatusCode::INTERNAL,
            bounded_status_message(std::string(rpc) + ": internal error: " + e.what())};
  }
}

PlannerService::PlannerService(ServerLimits limits, SessionRegistry& sessions, AccessTokens tokens)
    : limits_(limits),
      sessions_(sessions),
      tokens_(std::make_shared<const AccessTokens>(std::move(tokens))),
      exports_(limits.max_concurrent_exports, "exports", "limits.max_concurrent_exports"),
      frame_streams_(frame_streams_per_client(limits), "frame streams",
                     "limits.max_frame_streams_per_client", ConcurrencyLimit::Scope::kEachClient) {}

void PlannerService::replace_tokens(AccessTokens tokens) {
  tokens_.store(std::make_shared<const AccessTokens>(std::move(tokens)));
}

void PlannerService::reject_while_draining(const char* rpc) const {
  if (draining_) {
    throw RequestError(grpc::StatusCode::UNAVAILABLE,
                       std::string(rpc) + ": the server is shutting down");
  }
}

grpc::Status PlannerService::CreateSession(grpc::ServerContext* context,
                                           const ipp::v1::CreateSessionRequest* request,
                                           ipp::v1::Session* response) {
  return serve(context, "CreateSession", [&](const std::string& client) {
    reject_while_draining("CreateSession");
    validate_create_session(*request, limits_);
    ipp::v1::Session description;
    description.set_vehicle_id(request->vehicle_id());
    description.set_preset(request->preset().empty() ? std::string(kDefaultPreset)
                                                     : request->preset());
    *description.mutable_config() =
        resolve_session_config(request->preset(), request->config_yaml(), request->config());
    *description.mutable_bounds() = request->bounds();
    *description.mutable_target() = request->has_target() ? request->target() : request->bounds();
    *description.mutable_camera() =
        complete_camera(request->has_camera() ? &request->camera() : nullptr);
    validate_session_scales(description.config());
    validate_frame_reach(description);
    // Malformed anywhere before over a limit anywhere: a limit says that a
    // retry may pass.
    require_create_session_within(*request, limits_);
    require_session_scales_within(description.config(), description.camera(), limits_);
    description.set_seed(request->seed());
    description.set_mode(request->mode() == ipp::v1::PLANNING_MODE_UNSPECIFIED
                             ? ipp::v1::PLANNING_MODE_LOCK_STEP
                             : request->mode());
    description.set_created_unix_s(unix_now_s());
    description.set_client(client);
    description.set_request_id(request->request_id());
    // A newer client's fields, which the copies above carry along: unbounded
    // by any limit of ours, and echoed in every description.
    description.DiscardUnknownFields();
    // A session ended to make room goes at the end of the call.
    const auto [session, repeated, ended] = sessions_.create(std::move(description));
    *response = session->describe();
    spdlog::info("session {} {} for vehicle '{}' (preset {}){}", session->id(),
                 repeated ? "answered again" : "created", session->vehicle_id(), response->preset(),
                 client.empty() ? "" : " by '" + client + "'");
  });
}

grpc::Status PlannerService::GetSession(grpc::ServerContext* context,
                                        const ipp::v1::GetSessionRequest* request,
                                        ipp::v1::Session* response) {
  return serve(context, "GetSession", [&](const std::string& client) {
    *response = session_for(request->session_id(), client)->describe();
  });
}

grpc::Status PlannerService::ListSessions(grpc::ServerContext* context,
                                          const ipp::v1::ListSessionsRequest* request,
                                          ipp::v1::ListSessionsResponse* response) {
  return serve(context, "ListSessions", [&](const std::string& client) {
    if (!request->vehicle_id().empty())
      validate_printable_name(request->vehicle_id(), "vehicle_id");
    // A client sees its own sessions only.
    for (const auto& session : sessions_.list()) {
      if (session->client() != client) continue;
      if (request->vehicle_id().empty() || session->vehicle_id() == request->vehicle_id()) {
        *response->add_sessions() = session->describe();
      }
    }
  });
}

grpc::Status PlannerService::DeleteSession(grpc::ServerContext* context,
                                           const ipp::v1::DeleteSessionRequest* request,
                                           ipp::v1::DeleteSessionResponse*) {
  return serve(context, "DeleteSession", [&](const std::string& client) {
    session_for(request->session_id(), client);
    const std::shared_ptr<Session> removed = sessions_.remove(request->session_id());
    spdlog::info("session {} deleted", request->session_id());
  });
}

grpc::Status PlannerService::IntegrateFrame(grpc::ServerContext* context,
                                            const ipp::v1::SensorFrame* frame,
                                            ipp::v1::FrameAck* ack) {
  return serve(context, "IntegrateFrame", [&](const std::string& client) {
    reject_while_draining("IntegrateFrame");
    *ack = session_for(frame->session_id(), client)->integrate(*frame);
  });
}

grpc::Status PlannerService::StreamFrames(
    grpc::ServerContext* context,
    grpc::ServerReaderWriter<ipp::v1::FrameAck, ipp::v1::SensorFrame>* stream) {
  // One frame at a time: the next is read only once this one is integrated,
  // so a client sending faster is held back by the transport's flow control.
  return serve(context, "StreamFrames", [&](const std::string& client) {
    const auto slot = frame_streams_.acquire("StreamFrames", client);
    ipp::v1::SensorFrame frame;
    // A refusal an earlier call on this thread left behind is not the stream's.
    proto::take_refused_frame();
    proto::StallWatchdog idle([context] { context->TryCancel(); },
                              std::chrono::duration<double>(limits_.frame_stream_idle_s));
    const auto log_if_idle = [&] {
      if (idle.fired()) {
        spdlog::warn(
            "a frame stream from {} was cancelled: nothing got through for {} s "
            "(frame_stream_idle_s)",
            context->peer(), limits_.frame_stream_idle_s);
      }
    };
    int64_t frames_read = 0;
    while (stream->Read(&frame)) {
      idle.progressed();
      ++frames_read;
      reject_while_draining("StreamFrames");
      ipp::v1::FrameAck ack;
      try {
        // Looked up for every frame: a session deleted while its stream
        // goes on must not live on in it.
        ack = session_for(frame.session_id(), client)->integrate(frame);
      } catch (const RequestError& e) {
        // A bad frame is refused on its own; the stream goes on.
        ack.Clear();
        ack.set_sequence_number(frame.sequence_number());
        ack.set_outcome(ipp::v1::FRAME_OUTCOME_REJECTED);
        ack.set_message(e.status().error_message());
        ack.set_code(e.status().error_code());
      }
      if (!stream->Write(ack)) {
        log_if_idle();
        return;
      }
      idle.progressed();
    }
    log_if_idle();
    // Read ends at a frame that cannot be parsed as at the end of the stream.
    // Unlike a frame refused on its own, such a frame ends the stream: it has
    // no sequence number to acknowledge it by.
    if (const auto refusal = proto::take_refused_frame()) {
      throw RequestError(refusal->error_code(), "frame " + std::to_string(frames_read + 1) +
                                                    " of the stream: " + refusal->error_message());
    }
  });
}

grpc::Status PlannerService::NextTrajectory(grpc::ServerContext* context,
                                            const ipp::v1::NextTrajectoryRequest* request,
                                            ipp::v1::NextTrajectoryResponse* response) {
  return serve(context, "NextTrajectory", [&](const std::string& client) {
    reject_while_draining("NextTrajectory");
    // A numbered call cut off by the link plans on, so that the client
    // asking again gets the answer it lost rather than another plan; an
    // unnumbered one's answer could never be asked for again, and a server
    // shutting down gives up every budget under way.
    const bool numbered = request->request_number() != 0;
    *response = session_for(request->session_id(), client)
                    ->next_trajectory(*request, [this, context, numbered] {
                      return (draining_ || !numbered) && context->IsCancelled();
                    });
  });
}

grpc::Status PlannerService::GetTree(grpc::ServerContext* context,
                                     const ipp::v1::GetTreeRequest* request,
                                     ipp::v1::GetTreeResponse* response) {
  return serve(context, "GetTree", [&](const std::string& client) {
    *response = session_for(request->session_id(), client)->tree(call_given_up(*context));
  });
}

grpc::Status PlannerService::QueryMap(grpc::ServerContext* context,
                                      const ipp::v1::QueryMapRequest* request,
                                      ipp::v1::QueryMapResponse* response) {
  return serve(context, "QueryMap", [&](const std::string& client) {
    *response =
        session_for(request->session_id(), client)->query(*request, call_given_up(*context));
  });
}

grpc::Status PlannerService::GetMesh(grpc::ServerContext* context,
                                     const ipp::v1::GetMeshRequest* request,
                                     grpc::ServerWriter<ipp::v1::FileChunk>* writer) {
  return serve(context, "GetMesh", [&](const std::string& client) {
    require_field(ipp::v1::MeshFormat_IsValid(request->format()), "format",
                  "unknown value " + std::to_string(request->format()));
    stream_export(
        "GetMesh", session_for(request->session_id(), client),
        [](Session& session, const map::StopRequest& abandoned) {
          return session.mesh_ply(abandoned);
        },
        *context, *writer);
  });
}

grpc::Status PlannerService::GetOccupancyMap(grpc::ServerContext* context,
                                             const ipp::v1::GetOccupancyMapRequest* request,
                                             grpc::ServerWriter<ipp::v1::FileChunk>* writer) {
  return serve(context, "GetOccupancyMap", [&](const std::string& client) {
    require_field(ipp::v1::OccupancyFormat_IsValid(request->format()), "format",
                  "unknown value " + std::to_string(request->format()));
    stream_export(
        "GetOccupancyMap", session_for(request->session_id(), client),
        [request](Session& session, const map::StopRequest& abandoned) {
          return session.occupancy_map(request->format(), abandoned);
        },
        *context, *writer);
  });
}

grpc::Status PlannerService::GetStats(grpc::ServerContext* context,
                                      const ipp::v1::GetStatsRequest* request,
                                      ipp::v1::SessionStats* response) {
  return serve(context, "GetStats", [&](const std::string& client) {
    *response = session_for(request->session_id(), client)->stats(call_given_up(*context));
  });
}

std::shared_ptr<Session> PlannerService::session_for(const std::string& session_id,
                                                     const std::string& client) const {
  validate_session_id(session_id, "session_id");
  return sessions_.get(session_id, client);
}

void PlannerService::stream_export(const char* rpc, std::shared_ptr<Session> session,
                                   const ExportFile& make_file, grpc::ServerContext& context,
                                   grpc::ServerWriter<ipp::v1::FileChunk>& writer) {
  const auto slot = exports_.acquire(rpc);
  // A client that gives up while its file is made (or a shutdown past its
  // deadline, which cancels the calls left) frees the slot within a batch
  // of blocks rather than when the file is done, seconds later on a large map.
  const std::string bytes = make_file(*session, call_given_up(context));
  // Streaming needs only the bytes: a session deleted meanwhile goes now.
  session.reset();
  write_chunks(bytes, context, writer);
}

void PlannerService::write_chunks(const std::string& bytes, grpc::ServerContext& context,
                                  grpc::ServerWriter<ipp::v1::FileChunk>& writer) const {
  const std::size_t chunk = limits_.file_chunk_bytes;
  proto::StallWatchdog watchdog([&context] { context.TryCancel(); },
                                std::chrono::duration<double>(limits_.export_stall_s));
  ipp::v1::FileChunk message;
  message.set_total_bytes(bytes.size());
  for (std::size_t offset = 0; offset < bytes.size() || offset == 0; offset += chunk) {
    message.set_offset(offset);
    message.set_data(bytes.substr(offset, chunk));
    if (!writer.Write(message)) {
      // The client went away, or a chunk took too long to get through.
      if (watchdog.fired()) {
        spdlog::warn(
            "an export was cancelled: a chunk of {} bytes took over {} s to reach its "
            "client (export_stall_s)",
            chunk, limits_.export_stall_s);
      }
      return;
    }
    watchdog.progressed();
    if (bytes.empty()) break;
  }
}

}  // namespace ipp::service
