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

}  // namespace
}  // namespace ipp::service
