#include "planner_server.h"

#include <fmt/format.h>
#include <grpcpp/ext/proto_server_reflection_plugin.h>
#include <grpcpp/health_check_service_interface.h>
#include <grpcpp/resource_quota.h>
#include <grpcpp/server_builder.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <charconv>
#include <chrono>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "protobuf_log.h"

namespace ipp::service {
namespace {

constexpr const char* kServiceName = "ipp.v1.PlannerService";

// Checked here rather than by the settings' reader alone, so that a server
// embedded with settings built in code is held to the same limits.
ServerConfig checked(ServerConfig config) {
  check_limits_agree(config.limits);
  return config;
}

// gRPC's channel arguments take whole milliseconds.
int whole_milliseconds(double seconds) {
  return static_cast<int>(std::clamp(std::round(seconds * 1e3), 1.0,
                                     static_cast<double>(std::numeric_limits<int>::max())));
}

// None without a tokens file.
AccessTokens tokens_of(const ServerConfig& config) {
  if (config.tokens_file.empty()) return {};
  try {
    return AccessTokens::load(config.tokens_file);
  } catch (const std::runtime_error& e) {
    fail_setting("auth.tokens_file", e.what());
  }
}

}  // namespace

std::pair<std::string, int> split_host_port(const std::string& address) {
  const auto colon = address.rfind(':');
  if (colon == std::string::npos || colon == 0 || colon + 1 == address.size()) {
    throw std::runtime_error("listen address '" + address + "' is not HOST:PORT");
  }
  const std::string host = address.substr(0, colon);
  const std::string port_text = address.substr(colon + 1);
  int port = -1;
  const auto [end, error] =
      std::from_chars(port_text.data(), port_text.data() + port_text.size(), port);
  if (error != std::errc{} || end != port_text.data() + port_text.size() || port < 0 ||
      port > 65535) {
    throw std::runtime_error("listen address '" + address + "' has no valid port");
  }
  return {host, port};
}

PlannerServer::PlannerServer(ServerConfig config)
    : config_(checked(std::move(config))),
      sessions_(config_.limits),
      service_(config_.limits, sessions_, tokens_of(config_)),
      credentials_(listening_credentials(config_)) {}

PlannerServer::~PlannerServer() {
  shutdown();
}

void PlannerServer::start() {
  split_host_port(config_.listen);  // reject malformed addresses with a clear message
  send_protobuf_log_to_spdlog();
  grpc::EnableDefaultHealthCheckService(true);
  grpc::reflection::InitProtoReflectionServerBuilderPlugin();
  grpc::ServerBuilder builder;
  builder.AddListeningPort(config_.listen, credentials_.credentials, &port_);
  builder.SetMaxReceiveMessageSize(static_cast<int>(config_.limits.max_message_bytes));
  builder.SetMaxSendMessageSize(static_cast<int>(config_.limits.max_message_bytes));
  // Clients on unreliable links ping every 10 s during their calls to notice
  // a link gone silent, also while a stream carries no data (the vehicle
  // waits for a segment); gRPC's default would take that for abuse and drop
  // them.
  builder.AddChannelArgument(GRPC_ARG_HTTP2_MIN_RECV_PING_INTERVAL_WITHOUT_DATA_MS, 5000);
  // And pings them, so that the calls of a client gone silent end (each
  // holds a server thread) rather than wait on a dead connection.
  builder.AddChannelArgument(GRPC_ARG_KEEPALIVE_TIME_MS,
                             whole_milliseconds(config_.keepalive_time_s));
  builder.AddChannelArgument(GRPC_ARG_KEEPALIVE_TIMEOUT_MS,
                             whole_milliseconds(config_.keepalive_timeout_s));
  // So that no number of calls, or of streams left open, starts threads
  // without bound.
  grpc::ResourceQuota quota("ipp-server");
  quota.SetMaxThreads(static_cast<int>(config_.limits.max_server_threads));
  builder.SetResourceQuota(quota);
  builder.RegisterService(&service_);
  server_ = builder.BuildAndStart();
  if (!server_ || port_ == 0) {
    server_.reset();
    throw std::runtime_error("cannot listen on " + config_.listen);
  }
  if (!config_.tls_cert_file.empty()) {
    tls_monitor_ =
        std::make_unique<TlsFileMonitor>(config_.tls_cert_file, config_.tls_key_file,
                                         std::chrono::seconds(config_.tls_reload_interval_s));
  }
  auto* health = server_->GetHealthCheckService();
  health->SetServingStatus("", true);
  health->SetServingStatus(kServiceName, true);
  // Alone on its line: clients that start a server read the address there.
  spdlog::info("serving {}", security());
  spdlog::info("listening on {}", address());
}

std::string PlannerServer::security() const {
  std::string transport = "plaintext";
  if (!credentials_.valid_until.empty()) {
    transport = "TLS (certificate valid until " + credentials_.valid_until;
    if (credentials_.client_authorities > 0) {
      transport += fmt::format("; client certificates required, signed by one of {} authorities",
                               credentials_.client_authorities);
    }
    transport += ")";
  }
  if (service_.tokens_required()) return transport + ", bearer tokens required";
  if (credentials_.client_authorities > 0) {
    return transport + ", no tokens required: clients named by their certificates";
  }
  return transport + ", no tokens required";
}

void PlannerServer::reload_tokens() {
  if (config_.tokens_file.empty()) {
    spdlog::warn("no auth.tokens_file to reload: calls need no token");
    return;
  }
  try {
    AccessTokens tokens = tokens_of(config_);
    const std::size_t count = tokens.size();
    service_.replace_tokens(std::move(tokens));
    spdlog::info("tokens reloaded from {}: {} accepted", config_.tokens_file, count);
  } catch (const std::runtime_error& e) {
    spdlog::error("{}; not reloaded, the tokens in use stay", e.what());
  }
}

std::string PlannerServer::address() const {
  return split_host_port(config_.listen).first + ":" + std::to_string(port_);
}

void PlannerServer::begin_drain() {
  if (!server_ || service_.draining()) return;
  service_.set_draining(true);
  auto* health = server_->GetHealthCheckService();
  health->SetServingStatus("", false);
  health->SetServingStatus(kServiceName, false);
  spdlog::info("draining: health NOT_SERVING, new work refused");
}

void PlannerServer::shutdown() {
  if (!server_ || shut_down_) return;
  shut_down_ = true;
  begin_drain();
  const auto deadline = std::chrono::system_clock::now() +
                        std::chrono::duration_cast<std::chrono::system_clock::duration>(
                            std::chrono::duration<double>(config_.shutdown_deadline_s));
  server_->Shutdown(deadline);
  tls_monitor_.reset();
  spdlog::info("server stopped");
}

void PlannerServer::wait() {
  if (server_) server_->Wait();
}

}  // namespace ipp::service
