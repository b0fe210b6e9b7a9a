#pragma once

#include <grpcpp/channel.h>
#include <grpcpp/support/status.h>

#include <chrono>
#include <string>
#include <vector>

namespace ipp::testing {

struct RawCallResult {
  grpc::Status status;
  // Each reply's bytes, in order.
  std::vector<std::string> replies;
};

// Calls `method` ("/ipp.v1.PlannerService/GetSession") with `messages` as
// they are, bytes a generated stub could not send: written one after the
// other, then the replies read to the end. One message makes a unary or
// server-streaming call of it.
RawCallResult raw_call(grpc::Channel& channel, const std::string& method,
                       const std::vector<std::string>& messages,
                       std::chrono::seconds timeout = std::chrono::seconds(60));

}  // namespace ipp::testing
