#pragma once

#include <grpcpp/support/status.h>

#include <stdexcept>
#include <string>

namespace ipp::service {

// A request that cannot be served, with the gRPC status it maps to. Thrown
// by validation and session code; the RPC boundary turns it into a Status.
class RequestError : public std::runtime_error {
 public:
  RequestError(grpc::StatusCode code, const std::string& message)
      : std::runtime_error(message), code_(code) {}

  grpc::StatusCode code() const { return code_; }
  grpc::Status status() const { return {code_, what()}; }

 private:
  grpc::StatusCode code_;
};

// `field` is the dotted path of the offending field, e.g. "camera.intrinsics.fx_px".
[[noreturn]] inline void throw_invalid_field(const std::string& field, const std::string& problem) {
  throw RequestError(grpc::StatusCode::INVALID_ARGUMENT, field + ": " + problem);
}

inline void require_field(bool ok, const std::string& field, const std::string& problem) {
  if (!ok) throw_invalid_field(field, problem);
}

// For a field over one of the server's configured limits (`limits:`); a
// field's form is checked first.
inline void require_within_limit(bool ok, const std::string& field, const std::string& problem) {
  if (!ok) throw RequestError(grpc::StatusCode::RESOURCE_EXHAUSTED, field + ": " + problem);
}

}  // namespace ipp::service
