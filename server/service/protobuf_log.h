#pragma once

namespace ipp::service {

// Sends what protobuf logs to spdlog, in the server's format, rather than
// to stderr as it would. What it says of bytes it was given to parse (a
// string not UTF-8) is about a request the client is refused and told why:
// at debug, so that a client sending bad bytes cannot fill the log.
// Process-wide; takes effect once however often it is called.
void send_protobuf_log_to_spdlog();

}  // namespace ipp::service
