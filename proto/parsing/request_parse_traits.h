#pragma once

// Compiled into every user of the generated code (proto/CMakeLists.txt):
// gRPC's generated handlers parse requests through SerializationTraits,
// whose specialisations must be seen wherever the generated code is.

#include <google/protobuf/message.h>
#include <grpcpp/impl/codegen/proto_utils.h>
#include <grpcpp/support/byte_buffer.h>
#include <grpcpp/support/status.h>

#include <optional>

#include "ipp/v1/planner_service.pb.h"

namespace ipp::proto {

// Parses requests as gRPC's own traits do, except that protobuf's refusal
// (a string field not UTF-8, a broken encoding) is INVALID_ARGUMENT naming
// the field, not an INTERNAL error without a message. (Clients parse
// replies of unary calls through it too; they keep no more than whether a
// reply parsed.)
class RequestParseTraits {
 public:
  static grpc::Status Serialize(const google::protobuf::MessageLite& message,
                                grpc::ByteBuffer* buffer, bool* own_buffer);
  static grpc::Status Deserialize(grpc::ByteBuffer* buffer, google::protobuf::MessageLite* message);
};

// The refusal of the last request this thread could not parse, taken once.
// A stream's Read tells only that no message came: its handler asks here
// whether one came unparsable (the thread that reads is the one that parses).
std::optional<grpc::Status> take_unparsable_request();

}  // namespace ipp::proto

namespace grpc {

// The generated unary handlers parse every request as a MessageLite; stream
// handlers as its own type.
template <>
class SerializationTraits<google::protobuf::MessageLite> : public ipp::proto::RequestParseTraits {};
template <>
class SerializationTraits<ipp::v1::SensorFrame> : public ipp::proto::RequestParseTraits {};
template <>
class SerializationTraits<ipp::v1::GetMeshRequest> : public ipp::proto::RequestParseTraits {};
template <>
class SerializationTraits<ipp::v1::GetOccupancyMapRequest> : public ipp::proto::RequestParseTraits {
};

}  // namespace grpc
