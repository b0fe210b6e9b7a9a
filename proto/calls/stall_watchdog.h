#pragma once

#include <chrono>
#include <condition_variable>
#include <functional>
#include <mutex>
#include <thread>

namespace ipp::proto {

// Cancels a streaming call that makes no progress for `limit`: a
// synchronous Write or Read blocks for as long as the other side keeps its
// connection (keepalive pings are answered by its transport) but stops
// reading or answering, and a long-lived stream has no deadline of its own.
// `cancel` is the call context's TryCancel.
class StallWatchdog {
 public:
  StallWatchdog(std::function<void()> cancel, std::chrono::duration<double> limit);
  ~StallWatchdog();
  StallWatchdog(const StallWatchdog&) = delete;
  StallWatchdog& operator=(const StallWatchdog&) = delete;

  // A write or read went through: the stall is counted from now.
  void progressed();
  // Whether it cancelled the call.
  bool fired() const;
  std::chrono::duration<double> limit() const { return limit_; }

 private:
  using Clock = std::chrono::steady_clock;

  void watch(std::stop_token stop);

  const std::function<void()> cancel_;
  const Clock::duration limit_;
  mutable std::mutex mutex_;
  std::condition_variable_any woken_;
  Clock::time_point last_progress_;
  bool fired_ = false;
  // Last: it starts once the members it reads are.
  std::jthread thread_;
};

}  // namespace ipp::proto
