#include "stall_watchdog.h"

#include <utility>

namespace ipp::proto {

StallWatchdog::StallWatchdog(std::function<void()> cancel, std::chrono::duration<double> limit)
    : cancel_(std::move(cancel)),
      limit_(std::chrono::duration_cast<Clock::duration>(limit)),
      last_progress_(Clock::now()),
      thread_([this](std::stop_token stop) { watch(stop); }) {}

StallWatchdog::~StallWatchdog() {
  thread_.request_stop();
  thread_.join();
}

void StallWatchdog::progressed() {
  std::lock_guard lock(mutex_);
  last_progress_ = Clock::now();
}

bool StallWatchdog::fired() const {
  std::lock_guard lock(mutex_);
  return fired_;
}

void StallWatchdog::watch(std::stop_token stop) {
  std::unique_lock lock(mutex_);
  while (!stop.stop_requested()) {
    const auto due = last_progress_ + limit_;
    if (Clock::now() >= due) {
      fired_ = true;
      cancel_();
      return;
    }
    // Woken by the stop only; progress moves the next due time along.
    woken_.wait_until(lock, stop, due, [] { return false; });
  }
}

}  // namespace ipp::proto
