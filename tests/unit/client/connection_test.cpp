#include "connection.h"

#include <gtest/gtest.h>

#include <chrono>

namespace ipp::client {
namespace {

double seconds_until(std::chrono::system_clock::time_point deadline,
                     std::chrono::system_clock::time_point from) {
  return std::chrono::duration<double>(deadline - from).count();
}

TEST(Connection, ACallsDeadlineIsTheTimeoutPlusWhatTheServerMayWorkOnIt) {
  ClientOptions options;
  options.timeout_s = 2.0;
  const auto now = std::chrono::system_clock::now();
  EXPECT_NEAR(seconds_until(make_context(options)->deadline(), now), 2.0, 0.5);
  EXPECT_NEAR(seconds_until(make_context(options, 60.0)->deadline(), now), 62.0, 0.5);
}

}  // namespace
}  // namespace ipp::client
