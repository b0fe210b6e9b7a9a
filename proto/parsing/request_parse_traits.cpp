#include "parsing/request_parse_traits.h"

#include <google/protobuf/message.h>
#include <grpcpp/impl/codegen/proto_utils.h>
#include <grpcpp/support/byte_buffer.h>
#include <grpcpp/support/proto_buffer_reader.h>
#include <grpcpp/support/proto_buffer_writer.h>

#include <utility>

#include "parsing/buffer_bytes.h"
#include "parsing/unparsable_message.h"

namespace ipp::proto {
namespace {

thread_local std::optional<grpc::Status> refused_frame;

}  // namespace

grpc::Status ExplainingParseTraits::Serialize(const google::protobuf::MessageLite& message,
                                              grpc::ByteBuffer* buffer, bool* own_buffer) {
  return grpc::GenericSerialize<grpc::ProtoBufferWriter, google::protobuf::MessageLite>(
      message, buffer, own_buffer);
}

grpc::Status ExplainingParseTraits::Deserialize(grpc::ByteBuffer* buffer,
                                                google::protobuf::MessageLite* message) {
  if (buffer == nullptr) {
    return grpc::GenericDeserialize<grpc::ProtoBufferReader, google::protobuf::MessageLite>(
        buffer, message);
  }
  bool parsed = false;
  {
    grpc::ProtoBufferReader reader(buffer);
    if (!reader.status().ok()) return reader.status();
    parsed = message->ParseFromZeroCopyStream(&reader);
  }
  // Read again only when refused, to say why.
  std::string problem;
  if (!parsed) {
    // Every ipp.v1 message is a full one, with a descriptor to name fields.
    if (const auto* full = dynamic_cast<const google::protobuf::Message*>(message)) {
      problem = why_unparsable(*full->GetDescriptor(), bytes_of(*buffer));
    }
    if (problem.empty()) problem = message->GetTypeName() + ": not valid protobuf";
  }
  buffer->Clear();
  if (parsed) return grpc::Status::OK;
  return {grpc::StatusCode::INVALID_ARGUMENT, problem};
}

grpc::Status StreamFrameParseTraits::Deserialize(grpc::ByteBuffer* buffer,
                                                 google::protobuf::MessageLite* message) {
  grpc::Status status = ExplainingParseTraits::Deserialize(buffer, message);
  if (!status.ok()) refused_frame = status;
  return status;
}

std::optional<grpc::Status> take_refused_frame() {
  return std::exchange(refused_frame, std::nullopt);
}

}  // namespace ipp::proto
