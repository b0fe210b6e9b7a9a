#pragma once

#include <grpcpp/support/status.h>

#include <cstddef>
#include <stdexcept>
#include <string>

namespace ipp::service {

// gRPC sends a status's message in a header, which clients bound (8 KiB by
// default, refusing a larger one with a RESOURCE_EXHAUSTED of their own that
// hides the real error): messages, which may echo what the client sent, are
// cut to this many bytes, and say how long they were.
inline constexpr std::size_t kMaxStatusMessageBytes = 1024;
inline constexpr std::size_t kLongestStatusMessageBytes = kMaxStatusMessageBytes + 32;

inline std::string bounded_status_message(std::string message) {
  if (message.size() <= kMaxStatusMessageBytes) return message;
  const std::size_t total = message.size();
  std::size_t cut = kMaxStatusMessageBytes;
  // Not within a UTF-8 character (of at most four bytes; echoed bytes that
  // are not UTF-8 are cut where they fall).
  for (int back = 0; back < 3 && (static_cast<unsigned char>(message[cut]) & 0xC0) == 0x80;
       ++back) {
    --cut;
  }
  message.resize(cut);
  return message + "... (" + std::to_string(total) + " bytes in all)";
}

// A request that cannot be served, with the gRPC status it maps to. Thrown
// by validation and session code; the RPC boundary turns it into a Status.
class RequestError : public std::runtime_error {
 public:
  RequestError(grpc::StatusCode code, const std::string& message)
      : std::runtime_error(message), code_(code) {}

  grpc::StatusCode code() const { return code_; }
  grpc::Status status() const { return {code_, bounded_status_message(what())}; }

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
