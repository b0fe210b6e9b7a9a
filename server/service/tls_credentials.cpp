#include "tls_credentials.h"

#include <grpcpp/security/tls_certificate_provider.h>
#include <grpcpp/security/tls_credentials_options.h>

#include <utility>

#include "tls_pair.h"

namespace ipp::service {

ListeningCredentials listening_credentials(const ServerConfig& config) {
  if (config.tls_cert_file.empty()) return {grpc::InsecureServerCredentials(), {}};
  std::string valid_until = check_tls_pair(config.tls_cert_file, config.tls_key_file);
  const bool mutual = !config.tls_client_ca_file.empty();
  const int authorities = mutual ? check_client_authorities(config.tls_client_ca_file) : 0;
  // gRPC serves a changed pair (and trusts changed authorities) as it reads
  // them (a key of another certificate fails the handshakes from then on); a
  // file it cannot read leaves what is in use. TlsFileMonitor says which
  // happened to the pair.
  const auto provider =
      mutual ? std::make_shared<grpc::experimental::FileWatcherCertificateProvider>(
                   config.tls_key_file, config.tls_cert_file, config.tls_client_ca_file,
                   config.tls_reload_interval_s)
             : std::make_shared<grpc::experimental::FileWatcherCertificateProvider>(
                   config.tls_key_file, config.tls_cert_file, config.tls_reload_interval_s);
  grpc::experimental::TlsServerCredentialsOptions options(provider);
  options.watch_identity_key_cert_pairs();
  if (mutual) options.watch_root_certs();
  options.set_cert_request_type(mutual ? GRPC_SSL_REQUEST_AND_REQUIRE_CLIENT_CERTIFICATE_AND_VERIFY
                                       : GRPC_SSL_DONT_REQUEST_CLIENT_CERTIFICATE);
  return {grpc::experimental::TlsServerCredentials(options), std::move(valid_until), authorities};
}

}  // namespace ipp::service
