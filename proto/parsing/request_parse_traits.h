#pragma once

// Compiled into every user of the generated code (proto/CMakeLists.txt):
// gRPC's generated handlers parse requests through SerializationTraits,
// whose specialisations must be seen wherever the generated code is. Kept
// to declarations, since every file of the project that sees gRPC sees it.

#include <google/protobuf/message_lite.h>
#include <grpcpp/impl/serialization_traits.h>
#include <grpcpp/support/status.h>

#include <optional>

namespace grpc {
class ByteBuffer;
}  // namespace grpc

namespace ipp::v1 {
class GetMeshRequest;
class GetOccupancyMapRequest;
class SensorFrame;
}  // namespace ipp::v1

namespace ipp::proto {

// Serialises and parses as gRPC's own traits do, except that protobuf's
// refusal to parse (a string field not UTF-8, a broken encoding) is
// INVALID_ARGUMENT naming the field or the message, not INTERNAL without a
// message. (Unary replies pass through it too, on clients, which keep only
// whether a reply parsed.)
class ExplainingParseTraits {
 public:
  static grpc::Status Serialize(const google::protobuf::MessageLite& message,
                                grpc::ByteBuffer* buffer, bool* own_buffer);
  static grpc::Status Deserialize(grpc::ByteBuffer* buffer, google::protobuf::MessageLite* message);
};

// For the frames of StreamFrames, whose Read tells only that no message came:
// a refusal is also kept for the handler, which asks with take_refused_frame
// whether a frame came that could not be parsed (the thread that reads is
// the one that parses).
class StreamFrameParseTraits : public ExplainingParseTraits {
 public:
  static grpc::Status Deserialize(grpc::ByteBuffer* buffer, google::protobuf::MessageLite* message);
};

// The refusal of the last stream frame this thread could not parse, taken once.
std::optional<grpc::Status> take_refused_frame();

}  // namespace ipp::proto

namespace grpc {

// What the synchronous generated code parses requests as: every unary one
// as a MessageLite, a streaming one as its own type. (The test that sends
// a broken encoding to every method fails for a streaming one missing here.)
template <>
class SerializationTraits<google::protobuf::MessageLite>
    : public ipp::proto::ExplainingParseTraits {};
template <>
class SerializationTraits<ipp::v1::SensorFrame> : public ipp::proto::StreamFrameParseTraits {};
template <>
class SerializationTraits<ipp::v1::GetMeshRequest> : public ipp::proto::ExplainingParseTraits {};
template <>
class SerializationTraits<ipp::v1::GetOccupancyMapRequest>
    : public ipp::proto::ExplainingParseTraits {};

}  // namespace grpc
