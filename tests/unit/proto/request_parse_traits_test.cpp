// The refusal a stream frame's parse leaves for its handler: kept per thread,
// taken once, and left by stream frames only.
#include <grpcpp/support/byte_buffer.h>
#include <gtest/gtest.h>

#include <optional>
#include <string>
#include <thread>

#include "ipp/v1/planner_service.pb.h"
#include "parsing/request_parse_traits.h"

namespace ipp::proto {
namespace {

// A length-delimited field 1 that claims more bytes than follow.
grpc::ByteBuffer broken_encoding() {
  const std::string bytes(
      "\x0A\x05"
      "ab",
      4);
  grpc::Slice slice(bytes);
  return grpc::ByteBuffer(&slice, 1);
}

TEST(RequestParseTraits, AFrameThatCannotBeParsedLeavesItsRefusalOnceForItsThread) {
  take_refused_frame();
  grpc::ByteBuffer buffer = broken_encoding();
  ipp::v1::SensorFrame frame;
  const grpc::Status status = StreamFrameParseTraits::Deserialize(&buffer, &frame);
  ASSERT_EQ(status.error_code(), grpc::StatusCode::INVALID_ARGUMENT);

  std::optional<grpc::Status> elsewhere;
  std::thread([&] { elsewhere = take_refused_frame(); }).join();
  EXPECT_FALSE(elsewhere) << "another thread's refusal";

  const auto refusal = take_refused_frame();
  ASSERT_TRUE(refusal);
  EXPECT_EQ(refusal->error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_EQ(refusal->error_message(), status.error_message());
  EXPECT_FALSE(take_refused_frame()) << "taken twice";
}

TEST(RequestParseTraits, AFrameParsedLeavesNoRefusal) {
  take_refused_frame();
  ipp::v1::SensorFrame sent;
  sent.set_session_id("s-1");
  grpc::Slice slice(sent.SerializeAsString());
  grpc::ByteBuffer buffer(&slice, 1);
  ipp::v1::SensorFrame frame;
  ASSERT_TRUE(StreamFrameParseTraits::Deserialize(&buffer, &frame).ok());
  EXPECT_EQ(frame.session_id(), "s-1");
  EXPECT_FALSE(take_refused_frame());
}

// Unary requests carry their refusal in their own status; one left for a
// stream by them would end the next stream read on that server thread.
TEST(RequestParseTraits, AUnaryRequestThatCannotBeParsedLeavesNoRefusal) {
  take_refused_frame();
  grpc::ByteBuffer buffer = broken_encoding();
  ipp::v1::GetSessionRequest request;
  const grpc::Status status = ExplainingParseTraits::Deserialize(&buffer, &request);
  EXPECT_EQ(status.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_FALSE(take_refused_frame());
}

}  // namespace
}  // namespace ipp::proto
