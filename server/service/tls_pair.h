#pragma once

#include <string>

namespace ipp::service {

// Checks that tls.cert_file and tls.key_file hold a pair gRPC can serve:
// readable PEM, an unencrypted key that is the certificate's, a certificate
// valid now (gRPC would otherwise serve it and fail every handshake).
// Returns the end of the certificate's validity, e.g. "Mar  1 12:00:00 2027
// GMT"; throws std::runtime_error naming the setting at fault.
std::string check_tls_pair(const std::string& cert_file, const std::string& key_file);

// Checks that tls.client_ca_file holds certificates gRPC can verify clients
// by: readable PEM whose every certificate parses. Returns how many.
int check_client_authorities(const std::string& ca_file);

}  // namespace ipp::service
