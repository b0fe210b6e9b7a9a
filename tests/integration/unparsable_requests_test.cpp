// Bytes protobuf cannot parse as the request, sent to a real server on
// loopback as no generated stub would send them: each method refuses them
// with INVALID_ARGUMENT naming the field or the message, and the server
// holds nothing of them.
#include <google/protobuf/descriptor.h>
#include <gtest/gtest.h>

#include <string>

#include "integration/loopback_server.h"
#include "integration/raw_call.h"
#include "integration/sensor_frames.h"
#include "ipp/v1/planner_service.grpc.pb.h"

namespace ipp::testing {
namespace {

using grpc::StatusCode;

const google::protobuf::ServiceDescriptor& planner_service() {
  return *google::protobuf::DescriptorPool::generated_pool()->FindServiceByName(
      ipp::v1::PlannerService::service_full_name());
}

std::string path_of(const google::protobuf::MethodDescriptor& method) {
  return "/" + method.service()->full_name() + "/" + method.name();
}

// A stream's refusal names the frame it came at.
std::string as_refused_by(const google::protobuf::MethodDescriptor& method,
                          const std::string& problem) {
  return method.client_streaming() ? "frame 1 of the stream: " + problem : problem;
}

TEST(UnparsableRequests, EveryMethodRefusesABrokenEncodingNamingTheMessage) {
  LoopbackServer loopback;
  // A field tag with no value after it, a broken encoding of any message.
  const std::string broken("\x08", 1);
  for (int i = 0; i < planner_service().method_count(); ++i) {
    const auto& method = *planner_service().method(i);
    const auto result = raw_call(*loopback.channel, path_of(method), {broken});
    EXPECT_EQ(result.status.error_code(), StatusCode::INVALID_ARGUMENT) << method.name();
    EXPECT_EQ(result.status.error_message(),
              as_refused_by(method, method.input_type()->full_name() +
                                        ": the protobuf encoding is broken or cut short in "
                                        "the field at byte offset 0 of 1"))
        << method.name();
    EXPECT_TRUE(result.replies.empty()) << method.name();
  }
}

TEST(UnparsableRequests, EveryMethodNamesASessionIdThatIsNotUtf8) {
  LoopbackServer loopback;
  // session_id (field 1 of every request naming a session): a lead byte of
  // a two-byte character followed by no continuation byte.
  const std::string not_utf8("\x0a\x02\xC3\x28", 4);
  for (int i = 0; i < planner_service().method_count(); ++i) {
    const auto& method = *planner_service().method(i);
    const auto* field = method.input_type()->FindFieldByNumber(1);
    if (field == nullptr || field->name() != "session_id") continue;
    const auto result = raw_call(*loopback.channel, path_of(method), {not_utf8});
    EXPECT_EQ(result.status.error_code(), StatusCode::INVALID_ARGUMENT) << method.name();
    EXPECT_EQ(result.status.error_message(), as_refused_by(method, "session_id: not valid UTF-8"))
        << method.name();
  }
}

TEST(UnparsableRequests, ASessionRequestedWithAVehicleIdNotUtf8IsNotCreated) {
  LoopbackServer loopback;
  ipp::v1::CreateSessionRequest request;
  request.set_vehicle_id("drone-XY");
  *request.mutable_bounds() = make_box(-6, -6, -1, 6, 6, 4);
  std::string bytes = request.SerializeAsString();
  const auto at = bytes.find("XY");
  bytes[at] = '\xFF';
  const auto result = raw_call(*loopback.channel, "/ipp.v1.PlannerService/CreateSession", {bytes});
  EXPECT_EQ(result.status.error_code(), StatusCode::INVALID_ARGUMENT);
  EXPECT_EQ(result.status.error_message(), "vehicle_id: not valid UTF-8");

  grpc::ClientContext context;
  ipp::v1::ListSessionsResponse sessions;
  ASSERT_TRUE(loopback.stub->ListSessions(&context, {}, &sessions).ok());
  EXPECT_EQ(sessions.sessions_size(), 0);
}

}  // namespace
}  // namespace ipp::testing
