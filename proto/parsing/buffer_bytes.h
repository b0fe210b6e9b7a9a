#pragma once

#include <grpcpp/support/byte_buffer.h>

#include <string>

namespace ipp::proto {

// The bytes a gRPC buffer holds, in one piece.
std::string bytes_of(const grpc::ByteBuffer& buffer);

}  // namespace ipp::proto
