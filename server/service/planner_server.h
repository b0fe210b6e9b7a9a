#pragma once

#include <grpcpp/server.h>

#include <memory>
#include <string>

#include "planner_service.h"
#include "server_config.h"
#include "session_registry.h"
#include "tls_credentials.h"
#include "tls_file_monitor.h"

namespace ipp::service {

// A running gRPC server: PlannerService, the standard health service ("" and
// "ipp.v1.PlannerService") and server reflection.
class PlannerServer {
 public:
  // Reads the tokens file and the TLS certificate and key the settings name;
  // throws std::runtime_error naming the setting when one cannot be used, or
  // when the limits disagree (check_limits_agree).
  explicit PlannerServer(ServerConfig config);
  ~PlannerServer();

  // Binds config.listen (port 0 picks a free port). Throws std::runtime_error
  // when the address cannot be bound.
  void start();
  int port() const { return port_; }
  // The listen host with the bound port, e.g. "127.0.0.1:43121".
  std::string address() const;
  // "TLS (certificate valid until ...)" or "plaintext", and whether calls
  // need a token.
  std::string security() const;
  // Reads the tokens file again, so that tokens can be added and revoked
  // without a restart. Keeps the tokens in use when there is no tokens file
  // or it cannot be used; logs either way.
  void reload_tokens();

  // Health turns NOT_SERVING and new work is refused with UNAVAILABLE, while
  // reads and calls in flight go on.
  void begin_drain();
  // Stops accepting calls; cancels those still running after the configured
  // deadline. Idempotent.
  void shutdown();
  // Blocks until shutdown() completed.
  void wait();

 private:
  ServerConfig config_;
  SessionRegistry sessions_;
  PlannerService service_;
  ListeningCredentials credentials_;
  std::unique_ptr<TlsFileMonitor> tls_monitor_;
  std::unique_ptr<grpc::Server> server_;
  int port_ = 0;
  bool shut_down_ = false;
};

// Splits "HOST:PORT" ("[::1]:0" for IPv6); throws std::runtime_error.
std::pair<std::string, int> split_host_port(const std::string& address);

}  // namespace ipp::service
