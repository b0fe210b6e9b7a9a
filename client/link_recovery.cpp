#include "link_recovery.h"

#include <fmt/format.h>
#include <grpc/support/time.h>

#include <algorithm>
#include <iostream>
#include <thread>

#include "interruption.h"

namespace ipp::client {
namespace {

constexpr std::chrono::milliseconds kFirstPause{100};
constexpr std::chrono::milliseconds kLongestPause{1000};

}  // namespace

void LinkRecovery::pause_or_rethrow(const RpcError& error) {
  // With no window every call is made once, and the error is its own.
  if (error.code() != grpc::StatusCode::UNAVAILABLE || lost_ || window_s_ <= 0.0) {
    outage_began_.reset();
    throw error;
  }
  const auto now = Clock::now();
  if (!outage_began_) {
    outage_began_ = now;
    pause_ = kFirstPause;
    std::cerr << fmt::format("warning: {}; trying again for up to {} s\n", error.what(), window_s_);
  }
  const std::chrono::duration<double> lasted = now - *outage_began_;
  const char* signal_name = InterruptionGuard::received();
  const double remaining_s = window_s_ - lasted.count();
  if (signal_name != nullptr || remaining_s <= 0.0) {
    outage_began_.reset();
    lost_ = true;
    if (signal_name != nullptr) {
      throw CommandError(std::string("interrupted by ") + signal_name +
                         " while the server could not be reached");
    }
    throw RpcError(error,
                   fmt::format(" (still after {:.0f} s of trying, --reconnect-s)", lasted.count()));
  }
  const auto pause = std::chrono::duration_cast<std::chrono::microseconds>(
      std::min<std::chrono::duration<double>>(pause_, std::chrono::duration<double>(remaining_s)));
  // Connected already, the call failed for another reason (a server that is
  // draining, say): the whole pause, so as not to press it. Otherwise until
  // connected, at most the pause.
  if (channel_->GetState(false) == GRPC_CHANNEL_READY) {
    std::this_thread::sleep_for(pause);
  } else {
    // A span of time, so on the monotonic clock.
    channel_->WaitForConnected(gpr_time_add(gpr_now(GPR_CLOCK_MONOTONIC),
                                            gpr_time_from_micros(pause.count(), GPR_TIMESPAN)));
  }
  pause_ = std::min(2 * pause_, kLongestPause);
}

void LinkRecovery::went_through() {
  if (!outage_began_) return;
  const std::chrono::duration<double> lasted = Clock::now() - *outage_began_;
  std::cerr << fmt::format("the link to the server is back after {:.1f} s\n", lasted.count());
  outage_began_.reset();
  ++recoveries_;
}

}  // namespace ipp::client
