#include "service/concurrency_limit.h"

#include <gtest/gtest.h>

#include <optional>

#include "service/request_error.h"

namespace ipp::service {
namespace {

grpc::Status refusal_of(ConcurrencyLimit& limit) {
  try {
    const auto slot = limit.acquire("GetMesh");
  } catch (const RequestError& e) {
    return e.status();
  }
  return grpc::Status::OK;
}

TEST(ConcurrencyLimit, RefusesTheCallBeyondTheLimitNamingItsSetting) {
  ConcurrencyLimit limit(2, "exports", "limits.max_concurrent_exports");
  const auto first = limit.acquire("GetMesh");
  const auto second = limit.acquire("GetOccupancyMap");
  EXPECT_EQ(limit.in_use(), 2u);
  const auto refused = refusal_of(limit);
  EXPECT_EQ(refused.error_code(), grpc::StatusCode::UNAVAILABLE);
  EXPECT_EQ(refused.error_message(),
            "GetMesh: exports under way already reach limits.max_concurrent_exports (2); retry "
            "once one has ended");
  EXPECT_EQ(limit.in_use(), 2u) << "a refused call takes no slot";
}

TEST(ConcurrencyLimit, ASlotIsFreedWhenItsCallEndsAndNotBefore) {
  ConcurrencyLimit limit(1, "exports", "limits.max_concurrent_exports");
  {
    std::optional<ConcurrencyLimit::Slot> held(limit.acquire("GetMesh"));
    const ConcurrencyLimit::Slot moved = std::move(*held);
    held.reset();  // the moved-from slot gives nothing back
    EXPECT_EQ(limit.in_use(), 1u);
    EXPECT_EQ(refusal_of(limit).error_code(), grpc::StatusCode::UNAVAILABLE);
  }
  EXPECT_EQ(limit.in_use(), 0u);
  EXPECT_TRUE(refusal_of(limit).ok());
  EXPECT_EQ(limit.in_use(), 0u);
}

TEST(ConcurrencyLimit, EachClientHasALimitOfItsOwn) {
  ConcurrencyLimit limit(2, "frame streams", "limits.max_frame_streams_per_client",
                         ConcurrencyLimit::Scope::kEachClient);
  const auto first = limit.acquire("StreamFrames", "station-a");
  std::optional<ConcurrencyLimit::Slot> second(limit.acquire("StreamFrames", "station-a"));
  try {
    const auto third = limit.acquire("StreamFrames", "station-a");
    ADD_FAILURE() << "a third stream of one client";
  } catch (const RequestError& e) {
    EXPECT_EQ(e.status().error_code(), grpc::StatusCode::UNAVAILABLE);
    EXPECT_EQ(e.status().error_message(),
              "StreamFrames: frame streams of client 'station-a' under way already reach "
              "limits.max_frame_streams_per_client (2); retry once one has ended");
  }
  const auto other = limit.acquire("StreamFrames", "station-b");
  EXPECT_EQ(limit.in_use("station-a"), 2u);
  EXPECT_EQ(limit.in_use("station-b"), 1u);
  second.reset();
  EXPECT_EQ(limit.in_use("station-a"), 1u);
  EXPECT_NO_THROW(static_cast<void>(limit.acquire("StreamFrames", "station-a")));
}

TEST(ConcurrencyLimit, AServerWideLimitCountsEveryClientTogether) {
  ConcurrencyLimit limit(1, "exports", "limits.max_concurrent_exports");
  const auto held = limit.acquire("GetMesh", "station-a");
  EXPECT_EQ(limit.in_use(), 1u);
  try {
    const auto refused = limit.acquire("GetMesh", "station-b");
    ADD_FAILURE() << "a second export of another client";
  } catch (const RequestError& e) {
    EXPECT_EQ(e.status().error_code(), grpc::StatusCode::UNAVAILABLE);
  }
}

}  // namespace
}  // namespace ipp::service
