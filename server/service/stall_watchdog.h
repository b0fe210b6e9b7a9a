#pragma once

#include <grpcpp/server_context.h>

#include <chrono>
#include <condition_variable>
#include <mutex>
#include <thread>

namespace ipp::service {

// Cancels a server-streaming call whose writes make no progress for
// `limit`: a synchronous Write to a client that stopped reading blocks for
// as long as the client keeps its connection (keepalive pings are answered
// by its transport), holding whatever the call holds.
class StallWatchdog {
 public:
  StallWatchdog(grpc::ServerContext& context, std::chrono::duration<double> limit);
  ~StallWatchdog();
  StallWatchdog(const StallWatchdog&) = delete;
  StallWatchdog& operator=(const StallWatchdog&) = delete;

  // A write went through: the stall is counted from now.
  void progressed();
  // Whether it cancelled the call.
  bool fired() const;

 private:
  using Clock = std::chrono::steady_clock;

  void watch(std::stop_token stop);

  grpc::ServerContext& context_;
  const Clock::duration limit_;
  mutable std::mutex mutex_;
  std::condition_variable_any woken_;
  Clock::time_point last_progress_;
  bool fired_ = false;
  // Last: it starts once the members it reads are.
  std::jthread thread_;
};

}  // namespace ipp::service
