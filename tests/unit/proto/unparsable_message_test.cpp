// why_unparsable against bytes protobuf itself refuses or accepts: it names
// what protobuf refuses and finds nothing in what it accepts.
#include <gtest/gtest.h>

#include <string>

#include "ipp/v1/planner_service.pb.h"
#include "parsing/unparsable_message.h"

namespace ipp::proto {
namespace {

// `text` in the serialized bytes replaced by bytes of the same length that
// are not UTF-8 (a lone continuation byte, then a lead byte without one).
std::string with_invalid_utf8(std::string bytes, const std::string& text) {
  const auto at = bytes.find(text);
  EXPECT_NE(at, std::string::npos);
  bytes[at] = '\x80';
  bytes[at + 1] = '\xC3';
  return bytes;
}

template <typename Message>
std::string problem_of(const std::string& bytes) {
  Message parsed;
  EXPECT_FALSE(parsed.ParseFromString(bytes)) << "protobuf accepted it";
  return why_unparsable(*Message::descriptor(), bytes);
}

TEST(UnparsableMessage, NamesATopLevelStringThatIsNotUtf8) {
  ipp::v1::GetSessionRequest request;
  request.set_session_id("s-XY");
  EXPECT_EQ(
      problem_of<ipp::v1::GetSessionRequest>(with_invalid_utf8(request.SerializeAsString(), "XY")),
      "session_id: not valid UTF-8");
}

TEST(UnparsableMessage, NamesANestedStringByItsPathAndIndex) {
  ipp::v1::ListSessionsResponse sessions;
  sessions.add_sessions()->set_vehicle_id("first");
  sessions.add_sessions()->set_vehicle_id("second");
  sessions.add_sessions()->set_vehicle_id("third");
  EXPECT_EQ(problem_of<ipp::v1::ListSessionsResponse>(
                with_invalid_utf8(sessions.SerializeAsString(), "second")),
            "sessions[1].vehicle_id: not valid UTF-8");
}

TEST(UnparsableMessage, NamesWhereTheEncodingIsCutShort) {
  ipp::v1::QueryMapRequest request;
  request.set_session_id("s");
  request.add_points_m()->set_x(1.0);
  request.add_points_m()->set_y(2.0);
  const std::string bytes = request.SerializeAsString();
  ASSERT_EQ(bytes.size(), 25u);  // the id's 3 bytes, each point's 11
  // A third point (from offset 25) whose coordinate (from 27) is cut short.
  EXPECT_EQ(problem_of<ipp::v1::QueryMapRequest>(bytes + std::string("\x12\x03\x11\x00\x00", 5)),
            "points_m[2].y: the protobuf encoding is broken or cut short in the field at byte "
            "offset 27 of 30");
  // The second point (from offset 14) is longer than the bytes left.
  EXPECT_EQ(problem_of<ipp::v1::QueryMapRequest>(bytes.substr(0, 22)),
            "points_m[1]: the protobuf encoding is broken or cut short in the field at byte "
            "offset 14 of 22");
  // A tag cut short, and a tag with nothing after it.
  EXPECT_EQ(problem_of<ipp::v1::QueryMapRequest>(bytes + "\x80"),
            "ipp.v1.QueryMapRequest: the protobuf encoding is broken or cut short in the field at "
            "byte offset 25 of 26");
  EXPECT_EQ(problem_of<ipp::v1::QueryMapRequest>(std::string("\x10", 1)),
            "ipp.v1.QueryMapRequest: the protobuf encoding is broken or cut short in the field at "
            "byte offset 0 of 1");
}

TEST(UnparsableMessage, NamesBytesThatAreNoEncodingAtAll) {
  // Field number 0 (as the end of a message, and with another wire type),
  // and an end-group tag outside any group.
  for (const std::string& bytes :
       {std::string("\x00\x01", 2), std::string("\x02\x00", 2), std::string("\x0c", 1)}) {
    EXPECT_EQ(problem_of<ipp::v1::GetSessionRequest>(bytes).rfind(
                  "ipp.v1.GetSessionRequest: the protobuf encoding is broken", 0),
              0u)
        << problem_of<ipp::v1::GetSessionRequest>(bytes);
  }
}

TEST(UnparsableMessage, FindsNothingInWhatProtobufAccepts) {
  ipp::v1::CreateSessionRequest request;
  request.set_vehicle_id("vehicle \xC3\xA9");  // UTF-8 beyond ASCII
  request.mutable_bounds()->mutable_min_m()->set_x(-1.0);
  std::string bytes = request.SerializeAsString();
  // An unknown field, and the string field sent as a number: protobuf
  // keeps both as unknown fields.
  bytes += std::string("\xF8\x07\x05", 3);  // field 127, varint 5
  bytes += std::string("\x08\x07", 2);      // vehicle_id as varint 7
  ipp::v1::CreateSessionRequest parsed;
  ASSERT_TRUE(parsed.ParseFromString(bytes));
  EXPECT_EQ(why_unparsable(*ipp::v1::CreateSessionRequest::descriptor(), bytes), "");
}

}  // namespace
}  // namespace ipp::proto
