#include "parsing/request_parse_traits.h"

#include <grpcpp/support/proto_buffer_reader.h>
#include <grpcpp/support/proto_buffer_writer.h>

#include <utility>

#include "parsing/buffer_bytes.h"
#include "parsing/unparsable_message.h"

namespace ipp::proto {
namespace {

thread_local std::optional<grpc::Status> unparsable_request;

}  // namespace

grpc::Status RequestParseTraits::Serialize(const google::protobuf::MessageLite& message,
                                           grpc::ByteBuffer* buffer, bool* own_buffer) {
  return grpc::GenericSerialize<grpc::ProtoBufferWriter, google::protobuf::MessageLite>(
      message, buffer, own_buffer);
}

grpc::Status RequestParseTraits::Deserialize(grpc::ByteBuffer* buffer,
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
  grpc::Status refusal(grpc::StatusCode::INVALID_ARGUMENT, problem);
  unparsable_request = refusal;
  return refusal;
}

std::optional<grpc::Status> take_unparsable_request() {
  return std::exchange(unparsable_request, std::nullopt);
}

}  // namespace ipp::proto
