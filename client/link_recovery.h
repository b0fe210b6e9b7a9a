#pragma once

#include <chrono>
#include <memory>
#include <optional>
#include <type_traits>
#include <utility>

#include "connection.h"

namespace ipp::client {

// Rides out outages of the link to the server: a call that fails with
// UNAVAILABLE (the connection dropped, or the server cannot be reached) is
// made again after a pause, the pauses growing to a second, until it goes
// through or the outage has lasted the window. Only for calls that are safe
// to make twice. Any other failure and an outage longer than the window end
// the attempts with the call's error (saying how long it was tried), SIGINT
// or SIGTERM during an outage with "interrupted by" the signal. Once
// an outage has outlasted the window the link counts as lost: later calls
// are made once, so that what is saved after a failure does not wait for
// the window again at every call.
//
// Between attempts it waits on `channel` connecting rather than sleeping:
// the waiting drives gRPC's connection attempts, which otherwise progress
// only when a call is under way or gRPC's backup poller runs (every 5 s), and
// the next attempt follows as soon as the link is back.
class LinkRecovery {
 public:
  LinkRecovery(double window_s, std::shared_ptr<grpc::Channel> channel)
      : window_s_(window_s), channel_(std::move(channel)) {}

  template <typename Call>
  auto run(Call&& call) -> std::invoke_result_t<Call&> {
    while (true) {
      try {
        if constexpr (std::is_void_v<std::invoke_result_t<Call&>>) {
          call();
          went_through();
          return;
        } else {
          auto result = call();
          went_through();
          return result;
        }
      } catch (const RpcError& error) {
        pause_or_rethrow(error);
      }
    }
  }

  // Outages ridden out so far.
  int recoveries() const { return recoveries_; }

 private:
  using Clock = std::chrono::steady_clock;

  // Rethrows `error` unless another attempt is due, after the pause.
  void pause_or_rethrow(const RpcError& error);
  void went_through();

  double window_s_;
  std::shared_ptr<grpc::Channel> channel_;
  std::optional<Clock::time_point> outage_began_;
  std::chrono::milliseconds pause_{0};
  bool lost_ = false;
  int recoveries_ = 0;
};

}  // namespace ipp::client
