#pragma once

#include <grpcpp/security/server_credentials.h>

#include <memory>
#include <string>

#include "server_config.h"

namespace ipp::service {

// What ipp-server listens with.
struct ListeningCredentials {
  std::shared_ptr<grpc::ServerCredentials> credentials;
  // The end of the certificate's validity as read at start; empty for
  // plaintext.
  std::string valid_until;
  // How many authorities tls.client_ca_file holds, one of which must have
  // signed each client's certificate (0: clients need none).
  int client_authorities = 0;
};

// Plaintext without a tls section, else TLS with the configured certificate
// and key, which gRPC reads again every tls_reload_interval_s so that a
// renewed certificate is served without a restart; with tls.client_ca_file,
// clients must present a certificate one of its authorities signed. Throws
// std::runtime_error naming the setting when the files are not what it can
// serve (check_tls_pair, check_client_authorities).
ListeningCredentials listening_credentials(const ServerConfig& config);

}  // namespace ipp::service
