#include "integration/raw_call.h"

#include <grpcpp/client_context.h>
#include <grpcpp/impl/rpc_method.h>
#include <grpcpp/support/byte_buffer.h>
#include <grpcpp/support/sync_stream.h>

#include <memory>

#include "parsing/buffer_bytes.h"

namespace ipp::testing {

RawCallResult raw_call(grpc::Channel& channel, const std::string& method,
                       const std::vector<std::string>& messages, std::chrono::seconds timeout) {
  grpc::ClientContext context;
  context.set_deadline(std::chrono::system_clock::now() + timeout);
  // A bidirectional stream on the wire serves any kind of call: the server
  // handles it as the method's own kind. The generated stubs open their
  // calls this way too.
  const grpc::internal::RpcMethod rpc(method.c_str(), grpc::internal::RpcMethod::BIDI_STREAMING);
  std::unique_ptr<grpc::ClientReaderWriter<grpc::ByteBuffer, grpc::ByteBuffer>> call(
      grpc::internal::ClientReaderWriterFactory<grpc::ByteBuffer, grpc::ByteBuffer>::Create(
          &channel, rpc, &context));
  RawCallResult result;
  for (const std::string& message : messages) {
    grpc::Slice slice(message);
    grpc::ByteBuffer buffer(&slice, 1);
    if (!call->Write(buffer)) break;
  }
  call->WritesDone();
  for (grpc::ByteBuffer reply; call->Read(&reply);)
    result.replies.push_back(proto::bytes_of(reply));
  result.status = call->Finish();
  return result;
}

}  // namespace ipp::testing
